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

enum Suit { SPADES, HEARTS, DIAMONDS, CLUBS };

// The large centre pip. Shapes are built from filled ellipses and polygons so that they keep sharp,
// anti-aliased edges at any card size.
void drawPip(Mat& sprite, Point centre, int pip, Suit suit, double ink)
{
    const Scalar c(ink);
    switch (suit) {
    case SPADES: {
        ellipse(sprite, centre + Point(-pip / 2, 0), Size(pip * 6 / 10, pip / 2), 30, 0, 360, c, FILLED,
                LINE_AA);
        ellipse(sprite, centre + Point(pip / 2, 0), Size(pip * 6 / 10, pip / 2), -30, 0, 360, c, FILLED,
                LINE_AA);
        const std::vector<Point> top = {centre + Point(-pip, -pip / 6), centre + Point(0, -pip * 3 / 2),
                                        centre + Point(pip, -pip / 6)};
        const std::vector<Point> stem = {centre + Point(0, pip / 4), centre + Point(-pip / 2, pip * 5 / 4),
                                         centre + Point(pip / 2, pip * 5 / 4)};
        fillConvexPoly(sprite, top, c, LINE_AA);
        fillConvexPoly(sprite, stem, c, LINE_AA);
        break;
    }
    case HEARTS: {
        const int r = std::max(1, pip * 6 / 10);
        circle(sprite, centre + Point(-pip / 2, -pip / 3), r, c, FILLED, LINE_AA);
        circle(sprite, centre + Point(pip / 2, -pip / 3), r, c, FILLED, LINE_AA);
        const std::vector<Point> tip = {centre + Point(-pip * 11 / 10, -pip / 6),
                                        centre + Point(pip * 11 / 10, -pip / 6),
                                        centre + Point(0, pip * 4 / 3)};
        fillConvexPoly(sprite, tip, c, LINE_AA);
        break;
    }
    case DIAMONDS: {
        const std::vector<Point> d = {centre + Point(0, -pip * 7 / 5), centre + Point(pip, 0),
                                      centre + Point(0, pip * 7 / 5), centre + Point(-pip, 0)};
        fillConvexPoly(sprite, d, c, LINE_AA);
        break;
    }
    case CLUBS: {
        const int r = std::max(1, pip / 2);
        circle(sprite, centre + Point(0, -pip * 7 / 10), r, c, FILLED, LINE_AA);
        circle(sprite, centre + Point(-pip * 13 / 20, pip / 6), r, c, FILLED, LINE_AA);
        circle(sprite, centre + Point(pip * 13 / 20, pip / 6), r, c, FILLED, LINE_AA);
        const std::vector<Point> stem = {centre, centre + Point(-pip / 2, pip * 5 / 4),
                                         centre + Point(pip / 2, pip * 5 / 4)};
        fillConvexPoly(sprite, stem, c, LINE_AA);
        break;
    }
    }
}

// A playing card with a rounded outline, corner indices, a large pip and a printed hatch: sharp edges
// and texture at several scales, which is what makes motion hard to recover. Red suits print in a
// mid grey, as red ink does on a monochrome sensor, so that different cards differ in contrast too.
// The defaults draw the ace of spades of the card scene.
void drawCard(Size card, Mat& sprite, Mat& alpha, RNG& rng, const char* label = "A", Suit suit = SPADES)
{
    const double ink = (suit == HEARTS || suit == DIAMONDS) ? 95 : 20;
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

    drawPip(sprite, Point(card.width / 2, card.height / 2), std::max(3, card.width / 5), suit, ink);

    const double font = std::max(0.3, card.width / 90.0);
    const int thickness = std::max(1, card.width / 45);
    putText(sprite, label, Point(radius / 2, radius / 2 + (int)(22 * font)), FONT_HERSHEY_SIMPLEX, font,
            Scalar(ink), thickness, LINE_AA);
    putText(sprite, label, Point(card.width - radius / 2 - (int)(18 * font), card.height - radius / 2),
            FONT_HERSHEY_SIMPLEX, font, Scalar(ink), thickness, LINE_AA);
    rectangle(sprite, Rect(1, 1, card.width - 2, card.height - 2), Scalar(60), 1, LINE_AA);
}

// Premultiplied value and alpha in one two-channel image, so that a single warp moves both and they
// stay consistent along the anti-aliased outline.
Mat premultipliedSprite(const Mat& value, const Mat& alpha)
{
    Mat sprite;
    merge(std::vector<Mat>{value.mul(alpha), alpha}, sprite);
    return sprite;
}

// Composites a premultiplied sprite over the canvas, placed by the affine map from sprite to canvas
// coordinates. Only the sprite's bounding box is resampled: the scenes draw many small sprites per
// frame, and warping the whole frame for each would dominate the render time.
void compositeSprite(Mat& canvas, const Mat& sprite, const Matx23d& toCanvas)
{
    const double big = std::numeric_limits<double>::max();
    double x0 = big, y0 = big, x1 = -big, y1 = -big;
    for (Point2d p : {Point2d(0, 0), Point2d(sprite.cols, 0), Point2d(0, sprite.rows),
                      Point2d(sprite.cols, sprite.rows)}) {
        const double x = toCanvas(0, 0) * p.x + toCanvas(0, 1) * p.y + toCanvas(0, 2);
        const double y = toCanvas(1, 0) * p.x + toCanvas(1, 1) * p.y + toCanvas(1, 2);
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
    if (!(x1 > -2 && y1 > -2 && x0 < canvas.cols + 2 && y0 < canvas.rows + 2))
        return;  // entirely outside (or not finite)
    const Rect box = Rect(Point(cvFloor(x0) - 1, cvFloor(y0) - 1), Point(cvCeil(x1) + 2, cvCeil(y1) + 2)) &
                     Rect(0, 0, canvas.cols, canvas.rows);
    if (box.empty())
        return;
    Matx23d local = toCanvas;
    local(0, 2) -= box.x;
    local(1, 2) -= box.y;
    Mat patch;
    warpAffine(sprite, patch, local, box.size(), INTER_LINEAR, BORDER_CONSTANT, Scalar::all(0));
    for (int y = 0; y < box.height; y++) {
        float* c = canvas.ptr<float>(box.y + y) + box.x;
        const Vec2f* s = patch.ptr<Vec2f>(y);
        for (int x = 0; x < box.width; x++)
            c[x] = c[x] * (1.f - s[x][1]) + s[x][0];
    }
}

// A shaded, textured ball of radius r (pixels), centred in an odd-sized sprite: a mottled albedo with
// a dark seam like a sports ball (a sharp, curved feature for the motion to smear), Lambertian shading
// and a specular highlight from a light at the upper left. The outline is anti-aliased analytically so
// that the ball is round at any sub-pixel position.
Mat drawBall(double r, RNG& rng)
{
    const int n = 2 * cvCeil(r) + 3;
    const double c = (n - 1) / 2.0;
    const double base = rng.uniform(175.0, 230.0);
    Mat albedo = textured(Size(n, n), base - 50, base + 20, rng);
    ellipse(albedo, Point2d(c, c), Size2d(0.95 * r, r * rng.uniform(0.2, 0.55)), rng.uniform(0.0, 180.0), 0,
            360, Scalar(0.35 * base), std::max(1, cvRound(r / 7)), LINE_AA);

    const Vec3d light = normalize(Vec3d(-0.45, -0.6, 0.66));
    const Vec3d half = normalize(light + Vec3d(0, 0, 1));
    Mat value(n, n, CV_32F), alpha(n, n, CV_32F);
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            const double dx = (x - c) / r, dy = (y - c) / r, q = dx * dx + dy * dy;
            const Vec3d normal(dx, dy, std::sqrt(std::max(0.0, 1.0 - q)));
            const double lit = 0.3 + 0.7 * std::max(0.0, normal.dot(light) / std::max(1.0, std::sqrt(q)));
            const double spec = 70 * std::pow(std::max(0.0, normal.dot(half)), 30);
            value.at<float>(y, x) = (float)std::min(255.0, albedo.at<float>(y, x) * lit + spec);
            alpha.at<float>(y, x) = (float)std::min(1.0, std::max(0.0, r + 0.5 - std::sqrt(q) * r));
        }
    return premultipliedSprite(value, alpha);
}

// A macro rather than a function: CV_Check* messages must be string literals, and each scene names
// itself in them.
#define CACTI_CHECK_SCENE_ARGUMENTS(scene)                                                                   \
    CV_CheckGE(size.width, 32, scene " needs frames at least 32 pixels wide");                               \
    CV_CheckGE(size.height, 32, scene " needs frames at least 32 pixels high");                              \
    CV_CheckGE(frameCount, 1, scene " needs at least one frame (frameCount >= 1)");                          \
    CV_CheckGE(framesPerExposure, 1, "framesPerExposure (T) must be at least 1");                            \
    CV_Check(pixelsPerExposure, pixelsPerExposure >= 0 && std::isfinite(pixelsPerExposure),                  \
             "pixelsPerExposure must be finite and >= 0");                                                   \
    CV_Check(frames.kind(), frames.isMatVector(), scene " is rendered into a std::vector<cv::Mat>")

}  // namespace

void renderPlayingCardScene(Size size, int frameCount, int framesPerExposure, double pixelsPerExposure,
                            uint64 seed, OutputArrayOfArrays frames)
{
    CACTI_CHECK_SCENE_ARGUMENTS("the card scene");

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

void renderFallingBallsScene(Size size, int frameCount, int framesPerExposure, double pixelsPerExposure,
                             uint64 seed, OutputArrayOfArrays frames)
{
    CACTI_CHECK_SCENE_ARGUMENTS("the falling-balls scene");

    RNG rng(seed);
    const Mat background = textured(size, 40, 150, rng);

    // One ball per vertical lane: balls never overlap, so every ball stays trackable, and a lane's
    // ball is the only thing that moves in it.
    const int count = 5;
    const double lane = (double)size.width / count;
    const int fastest = rng.uniform(0, count);
    struct Ball
    {
        Mat sprite;
        double x, y0, speed, period;
    };
    std::vector<Ball> balls(count);
    const double perFrame = pixelsPerExposure / framesPerExposure;
    for (int k = 0; k < count; k++) {
        Ball& b = balls[k];
        const double rMax = std::max(1.5, std::min(0.5 * lane - 1.0, 0.2 * size.height));
        const double r = std::max(1.5, rng.uniform(0.6, 0.95) * rMax);
        b.x = (k + 0.5) * lane + rng.uniform(-1.0, 1.0) * std::max(0.0, 0.5 * lane - r - 0.5);
        b.speed = (k == fastest ? 1.0 : rng.uniform(0.6, 0.9)) * perFrame;
        b.sprite = drawBall(r, rng);
        // A ball re-enters at the top only once it has left the bottom entirely.
        b.period = size.height + b.sprite.rows + 2;
        const double phase = rng.uniform(0.0, 1.0);
        // The fastest ball starts at the top, so that it crosses the frame in the first exposures.
        b.y0 = k == fastest ? r + 1 + 0.1 * size.height * phase : -0.5 * b.sprite.rows - 1 + phase * b.period;
    }

    // A sensor integrates while the balls move several pixels per frame: each frame averages sharp
    // sub-frames spread evenly over its own time interval, centred on the frame's time.
    const int subframes = 8;
    std::vector<Mat>& out = *static_cast<std::vector<Mat>*>(frames.getObj());
    out.resize(frameCount);
    Mat canvas, sum;
    for (int i = 0; i < frameCount; i++) {
        sum = Mat::zeros(size, CV_32F);
        for (int s = 0; s < subframes; s++) {
            const double t = i + (s + 0.5) / subframes - 0.5;
            background.copyTo(canvas);
            for (const Ball& b : balls) {
                const double top = -0.5 * b.sprite.rows - 1;  // centre height when just above the frame
                double y = std::fmod(b.y0 + b.speed * t - top, b.period);
                y = top + (y < 0 ? y + b.period : y);
                const double c = (b.sprite.rows - 1) / 2.0;
                compositeSprite(canvas, b.sprite, Matx23d(1, 0, b.x - c, 0, 1, y - c));
            }
            sum += canvas;
        }
        GaussianBlur(sum / subframes, out[i], Size(), kLensSigma);
    }
}

void renderThrownCardsScene(Size size, int frameCount, int framesPerExposure, double pixelsPerExposure,
                            uint64 seed, OutputArrayOfArrays frames)
{
    CACTI_CHECK_SCENE_ARGUMENTS("the thrown-cards scene");

    RNG rng(seed);
    const Mat background = textured(size, 40, 150, rng);
    const int side = std::min(size.width, size.height);
    const Size card(std::max(8, cvRound(0.17 * side)), std::max(11, cvRound(0.24 * side)));
    const double halfDiagonal = 0.5 * std::hypot(card.width, card.height);
    const double scatter = 0.03 * side;  // how far from the centre the deck's cards start

    struct Face
    {
        const char* label;
        Suit suit;
    };
    const Face faces[] = {{"A", SPADES}, {"K", HEARTS}, {"Q", CLUBS}, {"J", DIAMONDS}, {"7", SPADES}};
    const int count = (int)(sizeof(faces) / sizeof(faces[0]));
    const int fastest = rng.uniform(0, count);
    const double spread = rng.uniform(0.0, 2 * CV_PI);
    struct Card
    {
        Mat sprite;
        Point2d start, direction;
        double angle, speed, spin;  // degrees; fraction of the fastest; corner speed over centre speed
    };
    std::vector<Card> cards(count);
    for (int k = 0; k < count; k++) {
        Card& c = cards[k];
        Mat value, alpha;
        drawCard(card, value, alpha, rng, faces[k].label, faces[k].suit);
        c.sprite = premultipliedSprite(value, alpha);
        c.start = Point2d(size.width / 2.0 + rng.uniform(-scatter, scatter),
                          size.height / 2.0 + rng.uniform(-scatter, scatter));
        // Directions spread round the circle, so that the deck flies apart rather than along a line.
        const double heading = spread + 2 * CV_PI * (k + rng.uniform(-0.2, 0.2)) / count;
        c.direction = Point2d(std::cos(heading), std::sin(heading));
        c.angle = rng.uniform(-25.0, 25.0);
        c.speed = k == fastest ? 1.0 : rng.uniform(0.7, 0.95);
        c.spin = (rng.uniform(0, 2) ? 1 : -1) * rng.uniform(0.5, 1.2);
    }

    // Drag slows every card as exp(-t/tau), so a card travels at most v0·tau in all. tau is chosen so
    // that the fastest card's whole flight stays within the reach that keeps it inside the frame at
    // any rotation, while it still covers pixelsPerExposure over the first exposure. Motions too fast
    // for that reach get the shortest drag allowed here, and those cards do leave the frame.
    const double reach = std::max(1.0, side / 2.0 - halfDiagonal - scatter * std::sqrt(2.0));
    const double firstExposure = std::min(pixelsPerExposure / reach, 0.9);  // 1 - exp(-T/tau)
    const double tau = firstExposure > 0 ? -framesPerExposure / std::log1p(-firstExposure) : 1.0;
    const double v0 = firstExposure > 0 ? pixelsPerExposure / (tau * firstExposure) : 0.0;  // px/frame

    std::vector<Mat>& out = *static_cast<std::vector<Mat>*>(frames.getObj());
    out.resize(frameCount);
    Mat canvas;
    const Point2d pivot((card.width - 1) / 2.0, (card.height - 1) / 2.0);
    for (int i = 0; i < frameCount; i++) {
        const double travelled = v0 * tau * (1 - std::exp(-i / tau));  // of the fastest card, pixels
        background.copyTo(canvas);
        for (const Card& c : cards) {
            const Point2d centre = c.start + c.direction * (c.speed * travelled);
            // Spin decays with the same drag; its rate is spin·v/halfDiagonal, radians per frame.
            const double angle = c.angle * CV_PI / 180 + c.spin * c.speed * travelled / halfDiagonal;
            const double co = std::cos(angle), si = std::sin(angle);
            const Matx23d toCanvas(co, -si, centre.x - (co * pivot.x - si * pivot.y), si, co,
                                   centre.y - (si * pivot.x + co * pivot.y));
            compositeSprite(canvas, c.sprite, toCanvas);
        }
        GaussianBlur(canvas, out[i], Size(), kLensSigma);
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
    if (name == "falling_balls")
        return renderFallingBallsScene(size, frameCount, framesPerExposure, pixelsPerExposure, seed, frames);
    if (name == "thrown_cards")
        return renderThrownCardsScene(size, frameCount, framesPerExposure, pixelsPerExposure, seed, frames);
    if (name == "static")
        return renderPlayingCardScene(size, frameCount, framesPerExposure, 0.0, seed, frames);
    String known;
    for (const String& n : syntheticSceneNames())
        known += (known.empty() ? "" : ", ") + n;
    CV_Error_(Error::StsBadArg,
              ("unknown synthetic scene '%s'; the built-in scenes are %s", name.c_str(), known.c_str()));
}

}  // namespace cacti
}  // namespace cv
