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

/* After a seek to frame 3003 at T = 10, the exposures start at 3010: coded frame 301 holds frames
   3010..3019, and through cactidec its sub-frames get those frames' offsets and PTS back. */
static int seek_phase()
{
    const int T = 10;
    const cv::Size size(32, 32);
    GstHarness* h =
        gst_harness_new_parse("cactienc frames-per-exposure=10 ! cactidec frames-per-exposure=10 solver=cls iterations=1");
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    const std::vector<cv::Mat> frames = scene("playing_card", size, 2 * T + 1, T, 10);
    for (int i = 0; i < 2 * T + 1; ++i) {
        const guint64 n = 3003 + i;
        // As videotestsrc stamps frame n at 300/1.
        const GstClockTime pts = gst_util_uint64_scale(n, GST_SECOND, 300);
        CHECK(gst_harness_push(h, image_buffer(frames[i], pts, gst_util_uint64_scale(n + 1, GST_SECOND, 300) - pts, n)) ==
              GST_FLOW_OK);
    }
    // Frames 3003..3009 start no exposure, 3010..3019 make one, 3020..3023 wait for more.
    CHECK(gst_harness_buffers_in_queue(h) == (guint)T);
    for (int k = 0; k < T; ++k) {
        GstBuffer* b = gst_harness_pull(h);
        const guint64 n = 3010 + k;
        CHECK(GST_BUFFER_OFFSET(b) == n);
        CHECK(GST_BUFFER_PTS(b) == gst_util_uint64_scale(n, GST_SECOND, 300));
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);
    return 0;
}

/* With no effects the coded frame is cv::cacti::sense of the frames with the built-in design,
   scaled so that the largest mask sum is the full scale, to the rounding of the output format.
   With a sensor effect the simulator codes with the same design: only the effect is added. Two
   exposures, the second coded into the images the first used, each against sense() of its own
   frames. */
static int coded_like_sense(const char* launch, double tolerance)
{
    const int T = 6;
    const cv::Size size(40, 32);
    GstHarness* h = gst_harness_new_parse(launch);
    gst_harness_set_sink_caps_str(h, caps_text("GRAY16_LE", size, 50).c_str());
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    const std::vector<cv::Mat> frames = scene("falling_balls", size, 2 * T, T, 20);
    std::vector<GstBuffer*> out = encode(h, frames);
    CHECK(out.size() == 2u);
    gst_harness_teardown(h);

    // The built-in design: MaskDesign's default print for this sensor, its part on the sensor, P = round(0.4·6).
    cv::cacti::MaskDesign design(size);
    design.frames = T;
    design.open = 2;
    const cv::cacti::Mask mask = design.sensorMask();
    for (int k = 0; k < 2; k++) {
        const cv::Mat coded = buffer_image(out[k], size.height, size.width, CV_16U);
        gst_buffer_unref(out[k]);
        std::vector<cv::Mat> x;
        for (int t = 0; t < T; t++) {
            cv::Mat v;
            frames[k * T + t].convertTo(v, CV_32F);
            x.push_back(v);
        }
        cv::Mat y, expected;
        cv::cacti::sense(x, mask, y);
        y.convertTo(expected, CV_16U, 65535.0 / (2 * 255.0));
        double worst = 0;
        cv::Mat diff;
        cv::absdiff(coded, expected, diff);
        cv::minMaxLoc(diff, nullptr, &worst);
        std::printf("exposure %d: largest difference from sense(): %g LSB (coded mean %.1f)\n", k, worst,
                    cv::mean(coded)[0]);
        CHECK(worst <= tolerance);
        CHECK(cv::mean(coded)[0] > 1000);
    }
    return 0;
}

static int matches_sense()
{
    return coded_like_sense("cactienc frames-per-exposure=6", 0);
}

/* The simulator's 12-bit ADC over a 10000 e- well, whose full scale is an always-open pixel at
   peak (6 sub-frames x 255): one ADC step is at most 1530 / 4095 frame units, and a coded LSB here
   is 2 x 255 / 65535 frame units (the largest mask sum, P = 2, is the full scale). Rounding to the
   step is then at most 0.5 x 1530 / 4095 x 65535 / 510 = 24.006 LSB, and the coded frame and the
   expected one are each rounded to a whole LSB. A coding with any other mask is off by thousands. */
static int sensor_effects_use_the_built_in_design()
{
    return coded_like_sense("cactienc frames-per-exposure=6 effects=quantization", 24.006 + 1);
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
    CHECK(!same_frames(ideal, noisy));
    CHECK(same_frames(noisy, again));
    CHECK(!same_frames(noisy, other));
    // Shot noise is zero-mean: the coded frames keep their brightness.
    const double a = cv::mean(ideal[0])[0], b = cv::mean(noisy[0])[0];
    std::printf("mean coded value: ideal %.1f, noisy %.1f\n", a, b);
    CHECK(std::abs(a - b) < 0.02 * a);

    /* With a mask file the read-out effects code every exposure: the dark offset is a fixed
       pattern, so it adds the same positive image to both (to within the rounding of each). */
    gchar* mask_path = g_build_filename(g_get_tmp_dir(), "cactienc-readout-mask.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(size, 4, 2, 3).save(mask_path);
    const std::string with_mask = std::string("cactienc frames-per-exposure=4 location=") + mask_path;
    const std::vector<cv::Mat> plain = encode_with(with_mask.c_str(), size, frames);
    const std::vector<cv::Mat> offset = encode_with((with_mask + " effects=dark_offset").c_str(), size, frames);
    g_remove(mask_path);
    g_free(mask_path);
    CHECK(plain.size() == 2u && offset.size() == 2u);
    cv::Mat bias[2];
    for (int k = 0; k < 2; k++) {
        CHECK(cv::countNonZero(offset[k] == 65535) == 0);
        cv::subtract(offset[k], plain[k], bias[k], cv::noArray(), CV_32F);
    }
    double smallest = 0;
    cv::minMaxLoc(bias[0], &smallest);
    std::printf("dark offset with a mask file: mean %.1f, smallest %.1f, largest change between exposures %.1f\n",
                cv::mean(bias[0])[0], smallest, cv::norm(bias[0], bias[1], cv::NORM_INF));
    CHECK(smallest > 0);
    CHECK(cv::norm(bias[0], bias[1], cv::NORM_INF) <= 1.0);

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
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", cv::Size(48, 32), 300).c_str());
    CHECK(gst_harness_push(h, image_buffer(cv::Mat(32, 48, CV_8U, cv::Scalar(9)), 0, kD, 0)) != GST_FLOW_OK);
    const std::string text = error_text(bus);
    CHECK(text.find("64x64") != std::string::npos && text.find("48x32") != std::string::npos);
    g_remove(path);
    g_free(path);
    return 0;
}

/* A mask file of another size than the caps is a negotiation error giving both sizes, said once
   however often BaseTransform tries the caps again. */
static int mask_size_once()
{
    gchar* path = g_build_filename(g_get_tmp_dir(), "cactienc-mask-16x12.yml", NULL);
    cv::cacti::Mask::shiftedNormalized(cv::Size(16, 12), 4, 2, 1).save(path);
    GstElement* e = gst_element_factory_make("cactienc", NULL);
    g_object_set(e, "location", path, NULL);
    GstHarness* h = gst_harness_new_with_element(e, "sink", "src");
    gst_object_unref(e);
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", cv::Size(32, 24), 300).c_str());
    for (int k = 0; k < 3; ++k)
        CHECK(gst_harness_push(h, image_buffer(cv::Mat(24, 32, CV_8U, cv::Scalar(9)), k * kD, kD, k)) != GST_FLOW_OK);
    const std::string text = error_text(bus);
    g_remove(path);
    g_free(path);
    CHECK(text.find("The mask does not fit the video.") == 0);
    CHECK(text.find("16x12") != std::string::npos && text.find("32x24") != std::string::npos);
    // error_text() took the first; there is no second.
    CHECK(error_text(bus).empty());
    return 0;
}

// A frame smaller than the caps say is a STREAM/FORMAT error that gives both sizes.
static int short_buffer()
{
    GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=4");
    BusHarness watched(h);
    GstBus* bus = watched.bus;
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", cv::Size(48, 32), 300).c_str());
    CHECK(gst_harness_push(h, image_buffer(cv::Mat(10, 10, CV_8U, cv::Scalar(9)), 0, kD, 0)) == GST_FLOW_ERROR);
    CHECK(bus_error_is(bus, GST_STREAM_ERROR, GST_STREAM_ERROR_FORMAT, {"The input buffer has 100 bytes, the caps need 1536."}));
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

static bool is_discont(GstBuffer* b)
{
    return GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DISCONT);
}

// Pushes three exposures of contiguous frames of T = 3 into @p h; only the first coded frame is DISCONT.
static int contiguous_start(GstHarness* h, const cv::Mat& f, bool flag_first)
{
    for (int i = 0; i < 9; ++i) {
        GstBuffer* b = image_buffer(f, i * kD, kD, i);
        if (i == 0 && flag_first)
            GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_DISCONT);
        CHECK(gst_harness_push(h, b) == GST_FLOW_OK);
    }
    CHECK(gst_harness_buffers_in_queue(h) == 3u);
    for (int n = 0; n < 3; ++n) {
        GstBuffer* b = gst_harness_pull(h);
        std::printf("first input flagged %d, coded frame %d: DISCONT %d\n", (int)flag_first, n,
                    (int)is_discont(b));
        CHECK(is_discont(b) == (n == 0));
        gst_buffer_unref(b);
    }
    return 0;
}

/* Only the coded frame after a start, a jump (a DISCONT input) or a flush is DISCONT, whether or
   not the first input is flagged (a GstBaseSrc flags it). The frames of the exposure a jump cuts
   short are dropped. */
static int discont()
{
    const int T = 3;
    const cv::Size size(16, 16);
    const cv::Mat f(size, CV_8U, cv::Scalar(100));
    GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=3");
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    CHECK(contiguous_start(h, f, true) == 0);
    gst_harness_teardown(h);

    h = gst_harness_new_parse("cactienc frames-per-exposure=3");
    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    CHECK(contiguous_start(h, f, false) == 0);
    // Frame 9 begins an exposure that the jump to frame 21 (a multiple of T, so it starts the next
    // exposure: see seek-phase) cuts short.
    CHECK(gst_harness_push(h, image_buffer(f, 9 * kD, kD, 9)) == GST_FLOW_OK);
    for (int i = 21; i < 21 + 2 * T; ++i) {
        GstBuffer* b = image_buffer(f, i * kD, kD, i);
        if (i == 21)
            GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_DISCONT);
        CHECK(gst_harness_push(h, b) == GST_FLOW_OK);
    }
    CHECK(gst_harness_buffers_in_queue(h) == 2u);
    for (int n = 0; n < 2; ++n) {
        GstBuffer* b = gst_harness_pull(h);
        std::printf("after the jump, coded frame %d: PTS %" GST_TIME_FORMAT " DISCONT %d\n", n,
                    GST_TIME_ARGS(GST_BUFFER_PTS(b)), (int)is_discont(b));
        CHECK(GST_BUFFER_PTS(b) == (GstClockTime)(21 + n * T) * kD);
        CHECK(is_discont(b) == (n == 0));
        gst_buffer_unref(b);
    }
    CHECK(gst_harness_push_event(h, gst_event_new_flush_start()));
    CHECK(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    CHECK(gst_harness_push_event(h, gst_event_new_segment(&segment)));
    for (int i = 0; i < 2 * T; ++i)
        CHECK(gst_harness_push(h, image_buffer(f, i * kD, kD, i)) == GST_FLOW_OK);
    CHECK(gst_harness_buffers_in_queue(h) == 2u);
    for (int n = 0; n < 2; ++n) {
        GstBuffer* b = gst_harness_pull(h);
        CHECK(is_discont(b) == (n == 0));
        gst_buffer_unref(b);
    }
    gst_harness_teardown(h);
    return 0;
}

static GstPadQueryFunction harness_src_query = NULL;
static const GstClockTime kUpstreamMax = 40 * GST_MSECOND;

// The harness's upstream answers a latency query with no maximum; this one has one, to check it.
static gboolean bounded_upstream_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    if (!harness_src_query(pad, parent, query))
        return FALSE;
    if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
        gboolean live;
        GstClockTime min;
        gst_query_parse_latency(query, &live, &min, NULL);
        gst_query_set_latency(query, live, min, kUpstreamMax);
    }
    return TRUE;
}

// The latency downstream sees, min and max.
static bool query_latency(GstHarness* h, GstClockTime& min, GstClockTime& max)
{
    GstQuery* q = gst_query_new_latency();
    const bool ok = gst_pad_peer_query(h->sinkpad, q);
    gboolean live;
    gst_query_parse_latency(q, &live, &min, &max);
    gst_query_unref(q);
    return ok;
}

/* The T - 1 frames the element holds before it codes are latency: at 300/1 and T = 10, 9/300 s on
   top of upstream's, min and max. With no framerate (0/1, or no caps yet) there is nothing to add. */
static int latency()
{
    const cv::Size size(16, 16);
    const GstClockTime upstream = 5 * GST_MSECOND;
    const GstClockTime held = gst_util_uint64_scale_int(GST_SECOND, 9, 300);
    GstClockTime min = 0, max = 0;

    GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=10");
    harness_src_query = GST_PAD_QUERYFUNC(h->srcpad);
    gst_pad_set_query_function(h->srcpad, bounded_upstream_query);
    gst_harness_set_upstream_latency(h, upstream);
    CHECK(query_latency(h, min, max));
    std::printf("no caps: %" GST_TIME_FORMAT " .. %" GST_TIME_FORMAT "\n", GST_TIME_ARGS(min), GST_TIME_ARGS(max));
    CHECK(min == upstream && max == kUpstreamMax);

    gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
    CHECK(query_latency(h, min, max));
    std::printf("300/1, T = 10: %" GST_TIME_FORMAT " .. %" GST_TIME_FORMAT "\n", GST_TIME_ARGS(min),
                GST_TIME_ARGS(max));
    CHECK(min == upstream + held);
    CHECK(max == kUpstreamMax + held);
    CHECK(gst_harness_query_latency(h) == upstream + held);
    gst_harness_teardown(h);

    h = gst_harness_new_parse("cactienc frames-per-exposure=10");
    gst_harness_set_upstream_latency(h, upstream);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=16,height=16,framerate=0/1");
    CHECK(query_latency(h, min, max));
    std::printf("0/1: %" GST_TIME_FORMAT "\n", GST_TIME_ARGS(min));
    CHECK(min == upstream);
    // Unbounded upstream stays unbounded.
    CHECK(max == GST_CLOCK_TIME_NONE);
    gst_harness_teardown(h);
    return 0;
}

// The WARNING messages on @p bus, as "message | debug", and whether each was STREAM/ENCODE.
static std::vector<std::string> warnings(GstBus* bus, bool& all_encode)
{
    std::vector<std::string> texts;
    all_encode = true;
    while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
        GError* err = NULL;
        gchar* dbg = NULL;
        gst_message_parse_warning(m, &err, &dbg);
        all_encode = all_encode && g_error_matches(err, GST_STREAM_ERROR, GST_STREAM_ERROR_ENCODE);
        texts.push_back(std::string(err->message) + " | " + (dbg ? dbg : ""));
        std::printf("warning: %s\n", texts.back().c_str());
        g_error_free(err);
        g_free(dbg);
        gst_message_unref(m);
    }
    return texts;
}

/* Frames left over at EOS are a STREAM warning on the bus that counts them; a stream of whole
   exposures ends with none. */
static int eos_warning()
{
    const int T = 5;
    const cv::Size size(16, 16);
    const cv::Mat f(size, CV_8U, cv::Scalar(50));
    for (int frames : {2 * T + 3, 2 * T + 1, 2 * T}) {
        GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=5");
        GstBus* bus = gst_bus_new();
        gst_element_set_bus(h->element, bus);
        gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
        for (int i = 0; i < frames; ++i)
            CHECK(gst_harness_push(h, image_buffer(f, i * kD, kD, i)) == GST_FLOW_OK);
        CHECK(gst_harness_push_event(h, gst_event_new_eos()));
        CHECK(gst_harness_buffers_in_queue(h) == 2u);
        bool encode = false;
        const std::vector<std::string> said = warnings(bus, encode);
        if (frames == 2 * T + 3) {
            CHECK(said.size() == 1u && encode);
            CHECK(said[0].rfind("3 frames at the end of the stream do not fill an exposure of 5 and were "
                                "dropped. | ", 0) == 0);
        } else if (frames == 2 * T + 1) {
            CHECK(said.size() == 1u && encode);
            CHECK(said[0].rfind("1 frame at the end of the stream does not fill an exposure of 5 and was "
                                "dropped. | ", 0) == 0);
        } else {
            CHECK(said.empty());
        }
        gst_element_set_bus(h->element, NULL);
        gst_object_unref(bus);
        gst_harness_teardown(h);
    }
    return 0;
}

/* Takes @p element, tries to start it and returns the error it fails with (NULL when it starts);
   g_error_free it. */
static GError* start_gerror(GstElement* element)
{
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(element, bus);
    GError* err = NULL;
    if (gst_element_set_state(element, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE)
        if (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
            gst_message_parse_error(m, &err, NULL);
            gst_message_unref(m);
        }
    gst_element_set_state(element, GST_STATE_NULL);
    gst_element_set_bus(element, NULL);
    gst_object_unref(bus);
    gst_object_unref(element);
    return err;
}

/* location that is a directory, an empty file, or a mask that no light passes (zero everywhere, as
   T patterns and as a shifted mask's native pattern) fails the state change with a message that
   names the file and says what is wrong, not OpenCV's assertion. gst_cacti_read_mask_file is
   cactidec's too. */
static int bad_mask_file()
{
    const cv::Size size(16, 16);
    const int T = 4;
    gchar* dir = g_dir_make_tmp("cactienc-XXXXXX", NULL);
    CHECK(dir != NULL);
    const std::string empty = std::string(dir) + "/empty.yml";
    const std::string patterns = std::string(dir) + "/closed-patterns.yml";
    const std::string native = std::string(dir) + "/closed-native.yml";
    const std::string open = std::string(dir) + "/open.yml";
    CHECK(g_file_set_contents(empty.c_str(), "", 0, NULL));
    cv::cacti::Mask::fromPatterns(std::vector<cv::Mat>(T, cv::Mat::zeros(size, CV_32F))).save(patterns);
    cv::cacti::Mask::fromNativePattern(cv::Mat::zeros(size.height, size.width + T - 1, CV_32F), T).save(native);
    // One open pixel in one sub-frame is a mask, if a poor one.
    std::vector<cv::Mat> one;
    for (int t = 0; t < T; ++t)
        one.push_back(cv::Mat::zeros(size, CV_32F));
    one[2].at<float>(5, 7) = 1.0f;
    cv::cacti::Mask::fromPatterns(one).save(open);

    const char* const kClosed = "is closed everywhere: no pixel is open in any sub-frame.";
    struct
    {
        std::string location;
        GstResourceError code;
        std::string says;
    } cases[] = {{dir, GST_RESOURCE_ERROR_READ, "is a directory."},
                 {empty, GST_RESOURCE_ERROR_READ, "is empty."},
                 {patterns, GST_RESOURCE_ERROR_SETTINGS, kClosed},
                 {native, GST_RESOURCE_ERROR_SETTINGS, kClosed}};
    for (const auto& c : cases) {
        GstElement* e = gst_element_factory_make("cactienc", NULL);
        g_object_set(e, "location", c.location.c_str(), NULL);
        GError* err = start_gerror(e);
        const std::string named = "Mask file \"" + c.location + "\" " + c.says;
        CHECK(resource_error_is(err, c.code, {named}));
        CHECK(err->message == named);
        g_error_free(err);
    }
    GstElement* e = gst_element_factory_make("cactienc", NULL);
    g_object_set(e, "location", open.c_str(), NULL);
    CHECK(start_gerror(e) == NULL);
    for (const std::string& f : {empty, patterns, native, open})
        g_remove(f.c_str());
    g_rmdir(dir);
    g_free(dir);
    return 0;
}

/* A pool that downstream proposes in the ALLOCATION query is where the coded frames go, and they
   hold what the element's own pool (a GstVideoBufferPool) gets. */
static int pool()
{
    const int T = 4;
    const cv::Size size(32, 32);
    const std::vector<cv::Mat> frames = scene("playing_card", size, 2 * T, T, 10);
    std::vector<cv::Mat> coded[2];
    for (int propose = 1; propose >= 0; --propose) {
        GstHarness* h = gst_harness_new_parse("cactienc frames-per-exposure=4");
        ProposedPool* proposed = propose ? new ProposedPool(h->sinkpad) : NULL;
        gst_harness_set_src_caps_str(h, caps_text("GRAY8", size, 300).c_str());
        std::vector<GstBuffer*> out = encode(h, frames);
        bool from_pool = out.size() == 2u;
        for (GstBuffer* b : out) {
            from_pool = from_pool && (proposed ? b->pool == proposed->pool
                                               : b->pool != NULL && GST_IS_VIDEO_BUFFER_POOL(b->pool));
            coded[propose].push_back(buffer_image(b, size.height, size.width, CV_8U));
            gst_buffer_unref(b);
        }
        const int queries = proposed ? proposed->queries : 0;
        gst_harness_teardown(h);
        delete proposed;
        std::printf("%s pool: %zu coded frames, all from it: %d\n", propose ? "proposed" : "own", out.size(),
                    from_pool);
        CHECK(from_pool);
        CHECK(!propose || queries >= 1);
    }
    CHECK(same_frames(coded[0], coded[1]));
    return 0;
}

int main(int argc, char** argv)
{
    return run_case(argc, argv,
                    {{"timestamps", timestamps},
                     {"matches-sense", matches_sense},
                     {"sensor-effects-design", sensor_effects_use_the_built_in_design},
                     {"effects", effects},
                     {"description-size", description_size},
                     {"round-trip", round_trip},
                     {"short-buffer", short_buffer},
                     {"mask-size-once", mask_size_once},
                     {"seek-phase", seek_phase},
                     {"discont", discont},
                     {"latency", latency},
                     {"eos-warning", eos_warning},
                     {"bad-mask-file", bad_mask_file},
                     {"pool", pool}});
}
