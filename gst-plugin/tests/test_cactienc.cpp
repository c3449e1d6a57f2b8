// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// GstHarness tests of cactienc and of the cactienc ! cactidec round trip: test_gst_cactienc CASE.

#include <cstdio>
#include <string>
#include <vector>

#include <glib/gstdio.h>
#include <gst/base/gstbasetransform.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include <opencv2/cacti.hpp>

#include "gst_test_utils.hpp"

static const GstClockTime kD = GST_SECOND / 300;  // one high-speed frame

// @p n frames of a built-in scene, 8-bit, of @p size.
static std::vector<cv::Mat> scene(const char* name, cv::Size size, int n, int T, double motion)
{
    std::vector<cv::Mat> frames, out;
    cv::cacti::renderSyntheticScene(name, size, n, T, motion, 1, frames);
    for (const cv::Mat& f : frames) {
        cv::Mat b;
        f.convertTo(b, CV_8U);
        out.push_back(b);
    }
    return out;
}

static std::string caps_text(const char* format, cv::Size size, int rate)
{
    return cv::format("video/x-raw,format=%s,width=%d,height=%d,framerate=%d/1", format, size.width, size.height, rate);
}

// Pushes @p frames at 300/s from offset 0 and returns what comes out.
static std::vector<GstBuffer*> encode(GstHarness* h, const std::vector<cv::Mat>& frames)
{
    for (size_t i = 0; i < frames.size(); ++i)
        gst_harness_push(h, image_buffer(frames[i], i * kD, kD, i));
    std::vector<GstBuffer*> out;
    while (GstBuffer* b = gst_harness_try_pull(h))
        out.push_back(b);
    return out;
}

// Every T frames make one coded frame at 1/T of the rate, stamped from its first frame to the end
// of its last, with offset first/T; an incomplete exposure at EOS makes nothing.
static int timestamps()
{
    const int T = 5;
    const cv::Size size(32, 32);
    GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=5");
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    std::vector<GstBuffer*> out = encode(h, scene("playing_card", size, 2 * T + 3, T, 10));
    CHECK(out.size() == 2u);
    for (int n = 0; n < 2; ++n) {
        CHECK(GST_BUFFER_PTS(out[n]) == (GstClockTime)(n * T) * kD);
        CHECK(GST_BUFFER_DURATION(out[n]) == (GstClockTime)T * kD);
        CHECK(GST_BUFFER_OFFSET(out[n]) == (guint64)n && GST_BUFFER_OFFSET_END(out[n]) == (guint64)n + 1);
        gst_buffer_unref(out[n]);
    }
    CHECK(gst_harness_push_event(h, gst_event_new_eos()));
    CHECK(gst_harness_buffers_in_queue(h) == 0u);
    GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
    CHECK(framerate_of(caps) == "60/1");
    gst_caps_unref(caps);
    gst_harness_teardown(h);

    // Upstream: a downstream that wants 30 coded frames/s asks for 300 frames/s.
    GstElement* e = gst_element_factory_make("cactienc", NULL);
    g_object_set(e, "frames-per-exposure", 10, NULL);
    h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    gst_harness_set_sink_caps_str(h, caps_text("GRAY16_LE", size, 30).c_str());
    GstCaps* peer = gst_caps_fixate(gst_pad_peer_query_caps(h->srcpad, NULL));
    CHECK(framerate_of(peer) == "300/1");
    gst_caps_unref(peer);
    gst_harness_teardown(h);
    return 0;
}

// With no effects the coded frame is cv::cacti::sense of the frames with the built-in design,
// scaled so that the largest mask sum is the full scale, to the rounding of the output format.
static int matches_sense()
{
    const int T = 6;
    const cv::Size size(40, 32);
    GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=6");
    gst_harness_set_sink_caps_str(h, caps_text("GRAY16_LE", size, 50).c_str());
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    const std::vector<cv::Mat> frames = scene("falling_balls", size, T, T, 20);
    std::vector<GstBuffer*> out = encode(h, frames);
    CHECK(out.size() == 1u);
    const cv::Mat coded = buffer_image(out[0], size.height, size.width, CV_16U);
    gst_buffer_unref(out[0]);
    gst_harness_teardown(h);

    const cv::cacti::Mask mask = cv::cacti::Mask::shiftedNormalized(size, T, 2, 7);  // P = round(0.4·6)
    std::vector<cv::Mat> x;
    for (const cv::Mat& f : frames) {
        cv::Mat v;
        f.convertTo(v, CV_32F);
        x.push_back(v);
    }
    cv::Mat y, expected;
    cv::cacti::sense(x, mask, y);
    y.convertTo(expected, CV_16U, 65535.0 / (2 * 255.0));
    double worst = 0;
    cv::Mat diff;
    cv::absdiff(coded, expected, diff);
    cv::minMaxLoc(diff, nullptr, &worst);
    std::printf("largest difference from sense(): %g LSB (coded mean %.1f)\n", worst, cv::mean(coded)[0]);
    CHECK(worst == 0);
    CHECK(cv::mean(coded)[0] > 1000);
    return 0;
}

static std::vector<cv::Mat> encode_with(const char* launch, cv::Size size, const std::vector<cv::Mat>& frames)
{
    GstHarness* h = gst_harness_new_parse(launch);
    gst_harness_set_sink_caps_str(h, caps_text("GRAY16_LE", size, 75).c_str());
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    std::vector<cv::Mat> images;
    for (GstBuffer* b : encode(h, frames)) {
        images.push_back(buffer_image(b, size.height, size.width, CV_16U));
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);
    return images;
}

static bool same(const std::vector<cv::Mat>& a, const std::vector<cv::Mat>& b)
{
    if (a.size() != b.size())
        return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (cv::norm(a[i], b[i], cv::NORM_INF) != 0)
            return false;
    return true;
}

// Effects are off unless listed; listed ones change the coded frames, reproducibly for a seed.
// A wrong effect, or a mask effect with a mask file, fails the state change with a clear message.
static int effects()
{
    const cv::Size size(48, 48);
    const std::vector<cv::Mat> frames = scene("playing_card", size, 8, 4, 10);
    const std::vector<cv::Mat> ideal = encode_with("cactienc frames-per-exposure=4", size, frames);
    const std::vector<cv::Mat> noisy = encode_with("cactienc frames-per-exposure=4 effects=shot_noise,read_noise", size, frames);
    const std::vector<cv::Mat> again = encode_with("cactienc frames-per-exposure=4 effects=shot_noise,read_noise", size, frames);
    const std::vector<cv::Mat> other =
        encode_with("cactienc frames-per-exposure=4 effects=shot_noise,read_noise seed=2", size, frames);
    CHECK(ideal.size() == 2u && noisy.size() == 2u);
    CHECK(!same(ideal, noisy));
    CHECK(same(noisy, again));
    CHECK(!same(noisy, other));
    // Shot noise is zero-mean: the coded frames keep their brightness.
    const double a = cv::mean(ideal[0])[0], b = cv::mean(noisy[0])[0];
    std::printf("mean coded value: ideal %.1f, noisy %.1f\n", a, b);
    CHECK(std::abs(a - b) < 0.02 * a);

    struct
    {
        const char* effects;
        const char* location;
        const char* needle;
    } bad[] = {{"shot_nois", NULL, "shot_nois"}, {"mask_fabrication_blur", "mask", "needs the built-in design"}};
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactienc-mask.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(size, 4, 2, 1).save(path);
    for (const auto& c : bad) {
        GstElement* e = gst_element_factory_make("cactienc", NULL);
        g_object_set(e, "effects", c.effects, "location", c.location ? path : NULL, NULL);
        CHECK(start_error(e).find(c.needle) != std::string::npos);
    }
    g_remove(path);
    g_free(path);
    return 0;
}

// A description of another frame size than the caps is a negotiation error naming both.
static int description_size()
{
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactienc-description.yml", NULL);
    CHECK(g_file_set_contents(path, "source: { type: static, width: 64, height: 64 }\nframes_per_exposure: 4\n", -1, NULL));
    GstElement* e = gst_element_factory_make("cactienc", NULL);
    g_object_set(e, "description", path, NULL);
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", cv::Size(48, 32), 300).c_str());
    CHECK(gst_harness_push(h, image_buffer(cv::Mat(32, 48, CV_8U, cv::Scalar(9)), 0, kD, 0)) != GST_FLOW_OK);
    const std::string text = error_text(bus);
    CHECK(text.find("64x64") != std::string::npos && text.find("48x32") != std::string::npos);
    gst_element_set_bus(h->element, NULL);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    g_remove(path);
    g_free(path);
    return 0;
}

/* cactienc ! cactidec with nothing but T: the falling-balls scene, 60 px of motion per exposure as
   in the paper's capture, comes back far better than the still estimate (each exposure's mean),
   which is the best a decoder that knew nothing of the mask could do. */
static int round_trip()
{
    const int T = 10, K = 3;
    const cv::Size size(128, 128);
    const std::vector<cv::Mat> truth = scene("falling_balls", size, K * T, T, 60.0);
    GstHarness* enc = gst_harness_new_parse("cactienc frames-per-exposure=10");
    gst_harness_set_sink_caps_str(enc, caps_text("GRAY16_LE", size, 30).c_str());
    gst_harness_set_src_caps_str(enc, caps_text("GRAY8", size, 300).c_str());
    std::vector<GstBuffer*> coded = encode(enc, truth);
    gst_harness_teardown(enc);
    CHECK(coded.size() == (size_t)K);

    GstHarness* dec = gst_harness_new_parse("cactidec frames-per-exposure=10 solver=gaptv");
    gst_harness_set_sink_caps_str(dec, caps_text("GRAY8", size, 300).c_str());
    gst_harness_set_src_caps_str(dec, caps_text("GRAY16_LE", size, 30).c_str());
    std::vector<cv::Mat> decoded, reference;
    for (GstBuffer* b : coded)
        CHECK(gst_harness_push(dec, b) == GST_FLOW_OK);
    for (int i = 0; i < K * T; ++i) {
        GstBuffer* b = gst_harness_pull(dec);
        CHECK(b != NULL);
        // The sub-frames land back on the timestamps of the frames that made them.
        CHECK(GST_BUFFER_PTS(b) == (GstClockTime)i * kD);
        CHECK(GST_BUFFER_OFFSET(b) == (guint64)i);
        cv::Mat f;
        buffer_image(b, size.height, size.width, CV_8U).convertTo(f, CV_32F);
        decoded.push_back(f);
        gst_buffer_unref(b);
    }
    gst_harness_teardown(dec);
    for (const cv::Mat& f : truth) {
        cv::Mat v;
        f.convertTo(v, CV_32F);
        reference.push_back(v);
    }
    const double psnr = cv::cacti::videoPSNR(reference, decoded, 255.0);
    // The still estimate: every sub-frame the exposure's mean.
    std::vector<cv::Mat> still;
    for (int k = 0; k < K; ++k) {
        cv::Mat mean = cv::Mat::zeros(size, CV_32F);
        for (int t = 0; t < T; ++t)
            mean += reference[k * T + t] / T;
        for (int t = 0; t < T; ++t)
            still.push_back(mean);
    }
    const double stillPsnr = cv::cacti::videoPSNR(reference, still, 255.0);
    std::printf("round trip PSNR %.2f dB (still estimate %.2f dB)\n", psnr, stillPsnr);
    CHECK(psnr >= 26.0);
    CHECK(psnr >= stillPsnr + 3.0);
    return 0;
}

int main(int argc, char** argv)
{
    return run_case(argc, argv,
                    {{"timestamps", timestamps},
                     {"matches-sense", matches_sense},
                     {"effects", effects},
                     {"description-size", description_size},
                     {"round-trip", round_trip}});
}
