// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

namespace cv {
namespace cacti {

namespace {

const double kLensSigma = 0.7;  // pixels

// Smooth random texture in [lo, hi]: white noise low-passed at two scales, like cloth or wood.
Mat textured(Size size, double lo, double hi, RNG& rng)
{
    Mat coarse(size, CV_32F), fine(size, CV_32F);
    rng.fill(coarse, RNG::NORMAL, 0, 1);
    rng.fill(fine, RNG::NORMAL, 0, 1);
    GaussianBlur(coarse, coarse, Size(), std::max(2.0, size.width / 40.0));
    GaussianBlur(fine, fine, Size(), 0.8);
    Mat t = coarse / (std::sqrt(mean(coarse.mul(coarse))[0]) + 1e-12) +
            0.5 * fine / (std::sqrt(mean(fine.mul(fine))[0]) + 1e-12);
    normalize(t, t, lo, hi, NORM_MINMAX);
    return t;
}

// A playing card (ace of spades) with a rounded outline, corner indices, a large pip and a printed
// hatch: sharp edges and texture at several scales, which is what makes motion hard to recover.
void drawCard(Size card, Mat& sprite, Mat& alpha, RNG& rng)
{
    sprite = textured(card, 205, 245, rng);
    alpha = Mat::zeros(card, CV_32F);
    const int radius = std::max(2, card.width / 10);
    const Rect inner(radius, radius, card.width - 2 * radius, card.height - 2 * radius);
    rectangle(alpha, Rect(radius, 0, inner.width, card.height), Scalar(1), FILLED);
    rectangle(alpha, Rect(0, radius, card.width, inner.height), Scalar(1), FILLED);
    for (Point c : {inner.tl(), Point(inner.br().x - 1, inner.y), Point(inner.x, inner.br().y - 1),
                    inner.br() - Point(1, 1)})
        circle(alpha, c, radius, Scalar(1), FILLED, LINE_AA);

    const int step = std::max(3, card.width / 12);
    for (int x = -card.height; x < card.width; x += step)
        line(sprite, Point(x, card.height), Point(x + card.height, 0), Scalar(185), 1, LINE_AA);

    const Point centre(card.width / 2, card.height / 2);
    const int pip = std::max(3, card.width / 5);
    ellipse(sprite, centre + Point(-pip / 2, 0), Size(pip * 6 / 10, pip / 2), 30, 0, 360, Scalar(20), FILLED,
            LINE_AA);
    ellipse(sprite, centre + Point(pip / 2, 0), Size(pip * 6 / 10, pip / 2), -30, 0, 360, Scalar(20), FILLED,
            LINE_AA);
    const std::vector<Point> top = {centre + Point(-pip, -pip / 6), centre + Point(0, -pip * 3 / 2),
                                    centre + Point(pip, -pip / 6)};
    const std::vector<Point> stem = {centre + Point(0, pip / 4), centre + Point(-pip / 2, pip * 5 / 4),
                                     centre + Point(pip / 2, pip * 5 / 4)};
    fillConvexPoly(sprite, top, Scalar(20), LINE_AA);
    fillConvexPoly(sprite, stem, Scalar(20), LINE_AA);

    const double font = std::max(0.3, card.width / 90.0);
    const int thickness = std::max(1, card.width / 45);
    putText(sprite, "A", Point(radius / 2, radius / 2 + (int)(22 * font)), FONT_HERSHEY_SIMPLEX, font,
            Scalar(20), thickness, LINE_AA);
    putText(sprite, "A", Point(card.width - radius / 2 - (int)(18 * font), card.height - radius / 2),
            FONT_HERSHEY_SIMPLEX, font, Scalar(20), thickness, LINE_AA);
    rectangle(sprite, Rect(1, 1, card.width - 2, card.height - 2), Scalar(60), 1, LINE_AA);
}

}  // namespace

void renderPlayingCardScene(Size size, int frameCount, int framesPerExposure, double pixelsPerExposure,
                            uint64 seed, OutputArrayOfArrays frames)
{
    CV_CheckGE(size.width, 32, "the card scene needs frames at least 32 pixels wide");
    CV_CheckGE(size.height, 32, "the card scene needs frames at least 32 pixels high");
    CV_CheckGE(frameCount, 1, "the card scene needs at least one frame");
    CV_CheckGE(framesPerExposure, 1, "framesPerExposure (T) must be at least 1");
    CV_Check(pixelsPerExposure, pixelsPerExposure >= 0 && std::isfinite(pixelsPerExposure),
             "pixelsPerExposure must be finite and >= 0");
    CV_Check(frames.kind(), frames.isMatVector(), "the card scene is rendered into a std::vector<cv::Mat>");

    RNG rng(seed);
    const Mat background = textured(size, 40, 150, rng);
    const Size card(std::max(12, size.width * 3 / 10), std::max(16, size.height * 5 / 10));
    Mat sprite, alpha;
    drawCard(card, sprite, alpha, rng);
    sprite = sprite.mul(alpha);  // premultiplied, so that resampling does not darken the outline twice

    // Pendulum: fastest at the centre of the swing, where it moves pixelsPerExposure per T frames.
    const double amplitude = std::max(1.0, (size.width - card.width) / 2.0 - 2.0);
    const double speed = pixelsPerExposure / framesPerExposure;  // pixels per frame at the centre
    const double omega = speed / amplitude;                      // radians per frame
    const double x0 = (size.width - card.width) / 2.0, y0 = (size.height - card.height) / 2.0;

    std::vector<Mat>& out = *static_cast<std::vector<Mat>*>(frames.getObj());
    out.resize(frameCount);
    for (int i = 0; i < frameCount; i++) {
        const double x = x0 + amplitude * std::sin(omega * i);
        const Matx23d shift(1, 0, x, 0, 1, y0);
        Mat moved, cover;
        warpAffine(sprite, moved, shift, size, INTER_LINEAR, BORDER_CONSTANT, Scalar(0));
        warpAffine(alpha, cover, shift, size, INTER_LINEAR, BORDER_CONSTANT, Scalar(0));
        // A lens never passes pixel-level detail at full contrast: blur by a small optical PSF.
        GaussianBlur(background.mul(1.0 - cover) + moved, out[i], Size(), kLensSigma);
    }
}

std::vector<String> syntheticSceneNames()
{
    return {"playing_card", "falling_balls", "thrown_cards", "static"};
}

void renderSyntheticScene(const String& name, Size size, int frameCount, int framesPerExposure,
                          double pixelsPerExposure, uint64 seed, OutputArrayOfArrays frames)
{
    if (name == "playing_card")
        return renderPlayingCardScene(size, frameCount, framesPerExposure, pixelsPerExposure, seed, frames);
    if (name == "static")
        return renderPlayingCardScene(size, frameCount, framesPerExposure, 0.0, seed, frames);
    String known;
    for (const String& n : syntheticSceneNames())
        known += (known.empty() ? "" : ", ") + n;
    CV_Error_(Error::StsBadArg, ("unknown synthetic scene '%s'; the built-in scenes are %s", name.c_str(),
                                 known.c_str()));
}

}  // namespace cacti
}  // namespace cv
