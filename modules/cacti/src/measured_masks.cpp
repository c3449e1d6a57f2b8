// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

namespace cv {
namespace cacti {

namespace {

String describe(const Mat& m)
{
    return format("%dx%d %s", m.cols, m.rows, typeToString(m.type()).c_str());
}

// Every frame must match the flat exactly: a capture of another size or depth is a wrong file, and
// silently converting it would hide that.
void checkLike(const Mat& m, const Mat& flat, const String& what)
{
    if (m.empty())
        CV_Error_(Error::StsBadArg, ("measureMasks: %s is empty", what.c_str()));
    if (m.channels() != 1)
        CV_Error_(Error::StsBadArg, ("measureMasks: %s has %d channels; captures must be single-channel",
                                     what.c_str(), m.channels()));
    if (m.size() != flat.size())
        CV_Error_(Error::StsBadSize, ("measureMasks: %s is %dx%d, but the flat is %dx%d", what.c_str(),
                                      m.cols, m.rows, flat.cols, flat.rows));
    if (m.depth() != flat.depth())
        CV_Error_(Error::StsBadArg,
                  ("measureMasks: %s is %s, but the flat is %s; give all frames in one depth", what.c_str(),
                   describe(m).c_str(), describe(flat).c_str()));
}

Mat asFloat(const Mat& m)
{
    Mat f;
    m.convertTo(f, CV_32F);
    return f;
}

}  // namespace

Mask measureMasks(InputArrayOfArrays capturesIn, InputArray flatIn, InputArray darkIn, int frames,
                  OutputArray lowFlatOut, double minFlat)
{
    if (frames < 1)
        CV_Error_(Error::StsBadArg, ("measureMasks: T = %d; it must be at least 1", frames));
    if (!(minFlat > 0 && minFlat < 1))
        CV_Error_(Error::StsBadArg, ("measureMasks: minFlat = %g; it must be in (0, 1)", minFlat));
    std::vector<Mat> captures;
    capturesIn.getMatVector(captures);
    const int n = (int)captures.size();
    if (n == 0 || n % frames != 0)
        CV_Error_(Error::StsBadArg,
                  ("measureMasks: %d captures for T = %d; give one per stage step (or whole repeats of "
                   "the sequence)",
                   n, frames));
    const Mat flat = flatIn.getMat();
    if (flat.empty())
        CV_Error(Error::StsBadArg, "measureMasks: the flat-field frame is empty");
    if (flat.channels() != 1)
        CV_Error_(Error::StsBadArg,
                  ("measureMasks: the flat has %d channels; frames must be single-channel", flat.channels()));
    const Mat dark = darkIn.getMat();
    if (!dark.empty())
        checkLike(dark, flat, "the dark frame");
    for (int i = 0; i < n; i++)
        checkLike(captures[i], flat, format("capture %d", i));

    const Mat darkF = dark.empty() ? Mat(flat.size(), CV_32F, Scalar(0)) : asFloat(dark);
    const Mat signal = asFloat(flat) - darkF;
    // The median, not the mean: vignetting and a few dead pixels should not move the reference.
    std::vector<float> values(signal.begin<float>(), signal.end<float>());
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    const double median = values[values.size() / 2];
    if (!(median > 0))
        CV_Error_(
            Error::StsBadArg,
            ("measureMasks: the flat has no signal above the dark frame (median flat - dark = %g)", median));
    const Mat low = signal < minFlat * median;
    Mat inverse;
    divide(1.0, Mat(max(signal, minFlat * median)), inverse);
    inverse.setTo(0, low);

    const int repeats = n / frames;
    std::vector<Mat> patterns(frames);
    for (int t = 0; t < frames; t++) {
        Mat sum(flat.size(), CV_32F, Scalar(0));
        for (int k = 0; k < repeats; k++)
            sum += asFloat(captures[k * frames + t]);
        // Average before clipping, so that the noise of the repeats cancels rather than rectifies.
        Mat m = (sum / repeats - darkF).mul(inverse);
        patterns[t] = min(max(m, 0.0), 1.0);
    }
    if (lowFlatOut.needed())
        low.copyTo(lowFlatOut);
    return Mask::fromPatterns(patterns, 1.0);
}

MaskComparison compareMasks(const Mask& measured, const Mask& predicted, double threshold,
                            InputArray unmeasuredIn)
{
    if (measured.empty() || predicted.empty())
        CV_Error(Error::StsBadArg, measured.empty() ? "compareMasks: the measured masks are empty"
                                                    : "compareMasks: the predicted masks are empty");
    if (measured.frames() != predicted.frames())
        CV_Error_(Error::StsBadArg, ("compareMasks: %d measured masks but %d predicted ones",
                                     measured.frames(), predicted.frames()));
    if (measured.size() != predicted.size())
        CV_Error_(Error::StsBadSize, ("compareMasks: the measured masks are %dx%d, the predicted ones %dx%d",
                                      measured.size().width, measured.size().height, predicted.size().width,
                                      predicted.size().height));
    if (!(threshold > 0))
        CV_Error_(Error::StsBadArg, ("compareMasks: threshold %g; it must be positive", threshold));
    const Mat unmeasured = unmeasuredIn.getMat();
    if (!unmeasured.empty() && (unmeasured.size() != measured.size() || unmeasured.type() != CV_8U))
        CV_Error_(Error::StsBadArg,
                  ("compareMasks: the unmeasured map is %s; it must be CV_8U of the masks' size %dx%d",
                   describe(unmeasured).c_str(), measured.size().width, measured.size().height));

    MaskComparison c;
    c.threshold = threshold;
    c.difference = Mat(measured.size(), CV_32F, Scalar(0));
    std::vector<Mat> squares;
    for (int t = 0; t < measured.frames(); t++) {
        Mat d;
        absdiff(measured.pattern(t), predicted.pattern(t), d);
        c.difference = max(c.difference, d);
        squares.push_back(d.mul(d));
    }
    c.flagged = c.difference > threshold;
    if (!unmeasured.empty()) {
        c.unmeasuredCount = countNonZero(unmeasured);
        c.flagged.setTo(255, unmeasured);
    }
    c.flaggedCount = countNonZero(c.flagged);
    Mat clean;
    Mat(c.flagged == 0).convertTo(clean, CV_32F, 1.0 / 255);
    const double pixels = (double)measured.size().area() * measured.frames();
    const int cleanCount = countNonZero(clean);
    double all = 0, unflagged = 0;
    for (const Mat& s : squares) {
        all += sum(s)[0];
        unflagged += sum(s.mul(clean))[0];
    }
    c.rmsDifference = std::sqrt(all / pixels);
    c.rmsUnflagged = cleanCount ? std::sqrt(unflagged / ((double)cleanCount * measured.frames())) : 0;
    minMaxLoc(c.difference, nullptr, &c.maxDifference);
    c.report = format("%d pixels, %d flagged (|measured - predicted| > %g in some pattern, %d unmeasured); "
                      "RMS difference %.4f (%.4f unflagged), largest %.4f",
                      measured.size().area(), c.flaggedCount, threshold, c.unmeasuredCount, c.rmsDifference,
                      c.rmsUnflagged, c.maxDifference);
    return c;
}

Mask fillUnmeasured(const Mask& measured, const Mask& predicted, InputArray unmeasuredIn)
{
    CV_Check(measured.frames(), !measured.empty() && !predicted.empty(), "fillUnmeasured: a mask is empty");
    if (measured.frames() != predicted.frames() || measured.size() != predicted.size())
        CV_Error_(Error::StsBadSize, ("fillUnmeasured: the measured masks are %dx%d with T = %d, the predicted ones "
                                      "%dx%d with T = %d",
                                      measured.size().width, measured.size().height, measured.frames(),
                                      predicted.size().width, predicted.size().height, predicted.frames()));
    const Mat unmeasured = unmeasuredIn.getMat();
    if (unmeasured.size() != measured.size() || unmeasured.type() != CV_8U)
        CV_Error_(Error::StsBadArg, ("fillUnmeasured: the unmeasured map is %s; it must be CV_8U of the masks' size "
                                     "%dx%d",
                                     describe(unmeasured).c_str(), measured.size().width, measured.size().height));
    std::vector<Mat> patterns(measured.frames());
    for (int t = 0; t < measured.frames(); t++) {
        patterns[t] = measured.pattern(t).clone();
        predicted.pattern(t).copyTo(patterns[t], unmeasured);
    }
    return Mask::fromPatterns(patterns);
}

}  // namespace cacti
}  // namespace cv
