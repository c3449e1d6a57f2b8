// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Tests of the V4L2 capture backend against FakeV4l2Device, and of the real system calls' open of
// a device that is not there: test_gst_v4l2 CASE (see main()). No check depends on how fast the
// machine is: timeouts are generous and only results are asserted, never durations.

#include <fcntl.h>
#include <linux/videodev2.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <glib.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include "fake_v4l2_device.hpp"
#include "gst_test_utils.hpp"
#include "gstcactiv4l2.h"

// Long enough never to run out on a loaded machine when a frame is there; a grab that waits this
// long has failed the test anyway.
static const guint kPatientMs = 20000;

static CactiCaptureSettings fake_settings()
{
    CactiCaptureSettings s;
    s.camera = "/dev/video0";
    s.timeout_ms = kPatientMs;
    return s;
}

/* The V4L2 capture of @p fake with settings @p s, opened and started; NULL (the error printed) when
   either fails. */
static std::unique_ptr<CactiCapture> started_capture(FakeV4l2Device& fake, const CactiCaptureSettings& s)
{
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
    if (capture && !error && capture->start(&error))
        return capture;
    std::printf("cannot start the capture: %s\n", error ? error->message : "no error given");
    g_clear_error(&error);
    return NULL;
}

//! Whether @p buffer holds frame @p k of @p fake's ramp as packed rows of @p width × @p height.
static bool holds_ramp(GstBuffer* buffer, guint64 k, guint32 width, guint32 height, guint32 pixelformat)
{
    const guint32 bpp = FakeV4l2Device::bytes_per_pixel(pixelformat);
    if (gst_buffer_get_size(buffer) != (gsize)width * height * bpp)
        return false;
    GstMapInfo map;
    if (!gst_buffer_map(buffer, &map, GST_MAP_READ))
        return false;
    bool same = true;
    for (guint32 y = 0; y < height && same; ++y)
        for (guint32 x = 0; x < width && same; ++x) {
            const guint8* p = map.data + ((gsize)y * width + x) * bpp;
            const guint32 value = bpp == 2 ? (guint32)(p[0] | p[1] << 8) : p[0];
            same = value == FakeV4l2Device::ramp(k, x, y, pixelformat);
        }
    gst_buffer_unmap(buffer, &map);
    return same;
}

// The real system calls: a path that does not exist is NOT_FOUND, and the message names it.
static int open_missing()
{
    const char* path = "/dev/video9";
    // The case means nothing on a machine that has this device.
    CHECK(!g_file_test(path, G_FILE_TEST_EXISTS));
    CactiCaptureSettings s;
    s.camera = path;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, cacti_v4l2_system_io(), &error);
    CHECK(!capture);
    CHECK(resource_error_is(error, GST_RESOURCE_ERROR_NOT_FOUND, {"\"/dev/video9\"", "does not exist"}));
    g_error_free(error);
    return 0;
}

// Other open failures are OPEN_READ_WRITE with the system's reason; the device is opened
// read-write and non-blocking (grab() waits in poll(), never in DQBUF).
static int open_denied()
{
    FakeV4l2Device fake;
    fake.open_errno = EACCES;
    GError* error = NULL;
    CHECK(!cacti_capture_new_v4l2(fake_settings(), &fake, &error));
    CHECK(resource_error_is(error, GST_RESOURCE_ERROR_OPEN_READ_WRITE, {"\"/dev/video0\"", g_strerror(EACCES)}));
    g_clear_error(&error);
    CHECK((fake.last_open_flags & O_ACCMODE) == O_RDWR);
    CHECK(fake.last_open_flags & O_NONBLOCK);

    // The fake's own missing path, as a check that the fake answers ENOENT as the kernel does.
    FakeV4l2Device other;
    CactiCaptureSettings s = fake_settings();
    s.camera = "/dev/video3";
    CHECK(!cacti_capture_new_v4l2(s, &other, &error));
    CHECK(resource_error_is(error, GST_RESOURCE_ERROR_NOT_FOUND, {"\"/dev/video3\""}));
    g_clear_error(&error);
    CHECK(other.open_fd_count() == 0);
    return 0;
}

// A node that is not a streaming capture device is refused, the message names the device and what
// it lacks, and the device is closed again. device_caps is the node's own and wins over capabilities.
static int not_capture()
{
    struct
    {
        guint32 capabilities, device_caps;
        const char* lacks;
    } cases[] = {
        {V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING, 0, "V4L2_CAP_VIDEO_CAPTURE"},
        {V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE, 0, "V4L2_CAP_STREAMING"},
        // Capture is another node of the same physical device.
        {V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING | V4L2_CAP_DEVICE_CAPS,
         V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING, "V4L2_CAP_VIDEO_CAPTURE"},
        {V4L2_CAP_VIDEO_CAPTURE_MPLANE | V4L2_CAP_STREAMING, 0, "multi-planar"},
    };
    for (const auto& c : cases) {
        FakeV4l2Device fake;
        fake.capabilities = c.capabilities;
        fake.device_caps = c.device_caps;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(fake_settings(), &fake, &error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS, {"\"/dev/video0\"", c.lacks}));
        g_clear_error(&error);
        CHECK(fake.open_fd_count() == 0);
        CHECK(fake.s_fmt_calls == 0);
    }
    // Without V4L2_CAP_DEVICE_CAPS, capabilities alone decide.
    FakeV4l2Device fake;
    fake.capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
    fake.device_caps = 0;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
    CHECK(capture && !error);
    return 0;
}

// Mono8, Mono12 and Mono16 ask for GREY, Y12 and Y16 at the region's size, and announce the
// matching GstVideoFormat and bit depth.
static int formats()
{
    struct
    {
        CactiPixelFormat format;
        guint32 fourcc;
        GstVideoFormat video;
        gint bit_depth;
    } cases[] = {
        {CACTI_PIXEL_MONO8, V4L2_PIX_FMT_GREY, GST_VIDEO_FORMAT_GRAY8, 8},
        {CACTI_PIXEL_MONO12, V4L2_PIX_FMT_Y12, GST_VIDEO_FORMAT_GRAY16_LE, 12},
        {CACTI_PIXEL_MONO16, V4L2_PIX_FMT_Y16, GST_VIDEO_FORMAT_GRAY16_LE, 16},
    };
    for (const auto& c : cases) {
        FakeV4l2Device fake;
        CactiCaptureSettings s = fake_settings();
        s.format = c.format;
        s.roi_width = 40;
        s.roi_height = 30;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.s_fmt_calls == 1);
        CHECK(fake.last_s_fmt.type == V4L2_BUF_TYPE_VIDEO_CAPTURE);
        CHECK(fake.last_s_fmt.fmt.pix.pixelformat == c.fourcc);
        CHECK(fake.last_s_fmt.fmt.pix.width == 40 && fake.last_s_fmt.fmt.pix.height == 30);
        CHECK(capture->format() == c.video);
        CHECK(capture->bit_depth() == c.bit_depth);
        CHECK(capture->width() == 40 && capture->height() == 30);
        // No region offset: the crop is left alone.
        CHECK(fake.s_selection_calls == 0);
    }
    return 0;
}

// A device answering another pixel format than asked is refused, naming both.
static int format_unsupported()
{
    FakeV4l2Device fake;
    fake.pixel_formats = {V4L2_PIX_FMT_YUYV};
    CactiCaptureSettings s = fake_settings();
    s.format = CACTI_PIXEL_MONO16;
    GError* error = NULL;
    CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
    CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS,
                            {"\"/dev/video0\"", "does not support Y16", "it offers YUYV"}));
    g_clear_error(&error);
    CHECK(fake.open_fd_count() == 0);
    return 0;
}

// Without a region size the device's current size is asked for, and the size the driver answers
// stands; with an explicit one, a driver that changes it is an error naming both sizes.
static int size_adjusted()
{
    {
        FakeV4l2Device fake;
        fake.initial_width = 100;
        fake.initial_height = 50;
        fake.width_step = 16;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.last_s_fmt.fmt.pix.width == 100 && fake.last_s_fmt.fmt.pix.height == 50);
        CHECK(capture->width() == 96 && capture->height() == 50);
    }
    {
        // Only the height is given: the width is the device's, the height must be kept.
        FakeV4l2Device fake;
        fake.discrete_sizes = {{320, 240}, {640, 480}};
        fake.initial_width = 640;
        fake.initial_height = 480;
        CactiCaptureSettings s = fake_settings();
        s.roi_height = 240;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(fake.last_s_fmt.fmt.pix.width == 640 && fake.last_s_fmt.fmt.pix.height == 240);
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS, {"\"/dev/video0\"", "640x240", "640x480"}));
        g_clear_error(&error);
    }
    {
        FakeV4l2Device fake;
        fake.width_step = 16;
        CactiCaptureSettings s = fake_settings();
        s.roi_width = 100;
        s.roi_height = 50;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(fake.last_s_fmt.fmt.pix.width == 100 && fake.last_s_fmt.fmt.pix.height == 50);
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS, {"\"/dev/video0\"", "100x50", "96x50"}));
        g_clear_error(&error);
        CHECK(fake.open_fd_count() == 0);
    }
    return 0;
}

// A region offset crops the sensor (V4L2_SEL_TGT_CROP) before the format is set; a device that
// cannot crop is a SETTINGS error; a negative region is refused before the device is touched.
static int crop()
{
    {
        FakeV4l2Device fake;
        CactiCaptureSettings s = fake_settings();
        s.roi_x = 8;
        s.roi_y = 4;
        s.roi_width = 32;
        s.roi_height = 16;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.s_selection_calls == 1);
        CHECK(fake.last_crop.left == 8 && fake.last_crop.top == 4);
        CHECK(fake.last_crop.width == 32 && fake.last_crop.height == 16);
        CHECK(capture->width() == 32 && capture->height() == 16);
    }
    {
        // No size: the rest of the sensor from the offset.
        FakeV4l2Device fake;
        fake.crop_bounds = {0, 0, 640, 480};
        CactiCaptureSettings s = fake_settings();
        s.roi_x = 40;
        s.roi_y = 80;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.last_crop.width == 600 && fake.last_crop.height == 400);
        CHECK(capture->width() == 600 && capture->height() == 400);
    }
    {
        // A driver that rounds the crop: the format follows the crop it made, without scaling.
        FakeV4l2Device fake;
        fake.crop_step = 64;
        CactiCaptureSettings s = fake_settings();
        s.roi_x = 40;
        s.roi_y = 80;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.last_s_fmt.fmt.pix.width == 576 && fake.last_s_fmt.fmt.pix.height == 384);
        CHECK(capture->width() == 576 && capture->height() == 384);
    }
    {
        FakeV4l2Device fake;
        fake.can_crop = false;
        CactiCaptureSettings s = fake_settings();
        s.roi_x = 8;
        s.roi_width = 32;
        s.roi_height = 16;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS, {"\"/dev/video0\"", "crop"}));
        g_clear_error(&error);
        CHECK(fake.s_fmt_calls == 0);
        CHECK(fake.open_fd_count() == 0);
    }
    {
        FakeV4l2Device fake;
        CactiCaptureSettings s = fake_settings();
        s.roi_width = -5;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS, {"\"/dev/video0\"", "negative"}));
        g_clear_error(&error);
        CHECK(fake.open_calls == 0);
    }
    return 0;
}

/* Frames of @p format with padded lines come out packed with exactly the fake's pixels, their
   ids are the fake's sequence numbers, every dequeued buffer goes straight back to the driver,
   and stop() ends streaming and gives back every buffer. */
static int stream_frames(CactiPixelFormat format, guint32 fourcc)
{
    const guint32 width = 24, height = 10;
    const int frames = 6;
    FakeV4l2Device fake;
    fake.line_padding = 12;
    CactiCaptureSettings s = fake_settings();
    s.format = format;
    s.roi_width = width;
    s.roi_height = height;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
    CHECK(capture && !error);
    CHECK(fake.current_format().bytesperline > width * FakeV4l2Device::bytes_per_pixel(fourcc));
    CHECK(capture->start(&error));
    CHECK(fake.streamon_calls == 1 && fake.streaming());
    CHECK(fake.last_reqbufs_granted > 0);
    const int granted = (int)fake.last_reqbufs_granted;
    CHECK(fake.mapped_count() == granted);
    CHECK(fake.held_by_app() == 0);
    for (int k = 0; k < frames; ++k) {
        CactiFrame frame;
        CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
        CHECK(!error && frame.buffer);
        CHECK(frame.frame_id == (guint64)k);
        const bool same = holds_ramp(frame.buffer, k, width, height, fourcc);
        gst_buffer_unref(frame.buffer);
        CHECK(same);
        CHECK(fake.held_by_app() == 0);
    }
    CHECK(fake.frames_dequeued() == (guint64)frames);
    CHECK(fake.qbuf_calls == granted + frames);
    capture->stop();
    CHECK(fake.streamoff_calls == 1 && !fake.streaming());
    CHECK(fake.mapped_count() == 0);
    CHECK(fake.buffer_count() == 0);
    CHECK(fake.last_reqbufs_asked == 0);
    // A second stop() has nothing left to do.
    capture->stop();
    CHECK(fake.streamoff_calls == 1);
    CactiFrame frame;
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_ERROR);
    CHECK(resource_error_is(error, GST_RESOURCE_ERROR_FAILED, {"\"/dev/video0\"", "not streaming"}));
    g_clear_error(&error);
    CHECK(!frame.buffer);
    capture.reset();
    CHECK(fake.open_fd_count() == 0);
    return 0;
}

static int streaming()
{
    return stream_frames(CACTI_PIXEL_MONO8, V4L2_PIX_FMT_GREY);
}

static int streaming_16bit()
{
    if (int rc = stream_frames(CACTI_PIXEL_MONO16, V4L2_PIX_FMT_Y16))
        return rc;
    return stream_frames(CACTI_PIXEL_MONO12, V4L2_PIX_FMT_Y12);
}

// Frame ids follow the sequence numbers through a skip (the gap stays visible) and through the
// 32-bit wrap (they go on counting); a restart of streaming counts from the driver's sequence again.
static int sequence()
{
    FakeV4l2Device fake;
    const guint32 sequences[] = {0xfffffffdu, 0xfffffffeu, 0xffffffffu, 0u, 3u, 4u};
    fake.sequence_of = [&](guint64 k) { return sequences[k % G_N_ELEMENTS(sequences)]; };
    const guint64 expected[] = {0xfffffffdull, 0xfffffffeull, 0xffffffffull, 0x100000000ull, 0x100000003ull,
                                0x100000004ull};
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
    CHECK(capture && !error);
    CHECK(capture->start(&error));
    for (guint64 id : expected) {
        CactiFrame frame;
        CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
        gst_buffer_unref(frame.buffer);
        CHECK(frame.frame_id == id);
    }
    capture->stop();
    fake.sequence_of = [](guint64 k) { return (guint32)(k - 6); };
    CHECK(capture->start(&error));
    CactiFrame frame;
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
    gst_buffer_unref(frame.buffer);
    CHECK(frame.frame_id == 0);
    return 0;
}

// A short frame (bytesused < sizeimage) and a frame the driver flags as bad are never pushed:
// each is LOST with its id and no buffer, its V4L2 buffer is requeued, and the next frame is fine.
static int short_read()
{
    FakeV4l2Device fake;
    fake.short_frames = {2};
    fake.error_frames = {4};
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
    CHECK(capture && !error);
    CHECK(capture->start(&error));
    const CactiGrabResult expected[] = {CACTI_GRAB_OK, CACTI_GRAB_OK, CACTI_GRAB_LOST, CACTI_GRAB_OK,
                                        CACTI_GRAB_LOST, CACTI_GRAB_OK};
    for (guint64 k = 0; k < G_N_ELEMENTS(expected); ++k) {
        CactiFrame frame;
        const CactiGrabResult result = capture->grab(frame, &error);
        CHECK(result == expected[k]);
        CHECK(!error);
        CHECK(frame.frame_id == k);
        CHECK((frame.buffer != NULL) == (result == CACTI_GRAB_OK));
        if (frame.buffer) {
            const bool same = holds_ramp(frame.buffer, k, 64, 48, V4L2_PIX_FMT_GREY);
            gst_buffer_unref(frame.buffer);
            CHECK(same);
        }
        CHECK(fake.held_by_app() == 0);
    }
    return 0;
}

/* A device that vanishes after two frames: the third grab is an ERROR saying so, whether poll()
   reports it (POLLERR|POLLHUP, as an unplugged device) or only DQBUF does (ENODEV); stop() and the
   destructor then still release every mapping and close the device. */
static int vanish()
{
    for (bool pollerr : {true, false}) {
        FakeV4l2Device fake;
        fake.vanish_after_frames = 2;
        fake.vanish_reports_pollerr = pollerr;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
        CHECK(capture && !error);
        CHECK(capture->start(&error));
        for (int k = 0; k < 2; ++k) {
            CactiFrame frame;
            CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
            gst_buffer_unref(frame.buffer);
        }
        CactiFrame frame;
        CHECK(capture->grab(frame, &error) == CACTI_GRAB_ERROR);
        CHECK(!frame.buffer);
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_READ, {"\"/dev/video0\"", "vanished"}));
        g_clear_error(&error);
        // A caller that grabs again gets the error again, not a crash or a hang.
        CHECK(capture->grab(frame, &error) == CACTI_GRAB_ERROR);
        g_clear_error(&error);
        capture->stop();
        CHECK(fake.mapped_count() == 0);
        capture->stop();
        capture.reset();
        CHECK(fake.open_fd_count() == 0);
    }
    // Vanished while streaming and destroyed without stop().
    FakeV4l2Device fake;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
    CHECK(capture && capture->start(&error));
    fake.vanish_now();
    capture.reset();
    CHECK(fake.mapped_count() == 0);
    CHECK(fake.open_fd_count() == 0);
    return 0;
}

// A silent device: TIMEOUT with a READ error naming the device and the timeout.
static int timeout()
{
    FakeV4l2Device fake;
    fake.frame_limit = 0;
    CactiCaptureSettings s = fake_settings();
    s.timeout_ms = 50;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = started_capture(fake, s);
    CHECK(capture);
    CactiFrame frame;
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_TIMEOUT);
    CHECK(!frame.buffer);
    CHECK(resource_error_is(error, GST_RESOURCE_ERROR_READ, {"No frame from V4L2 device \"/dev/video0\" within 50 ms"}));
    g_clear_error(&error);
    // The device speaking again ends the silence.
    fake.release_frames(1);
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
    gst_buffer_unref(frame.buffer);
    return 0;
}

/* A grab asleep on a silent device returns FLUSHING once another thread calls unlock(), and so
   does every grab until unlock_stop(); then grabbing works again. */
static int unlock()
{
    FakeV4l2Device fake;
    fake.frame_limit = 0;
    CactiCaptureSettings s = fake_settings();
    // If unlock() did not wake it, the grab would end in TIMEOUT after this, failing the check.
    s.timeout_ms = 60000;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = started_capture(fake, s);
    CHECK(capture);
    CactiGrabResult result = CACTI_GRAB_OK;
    GError* grab_error = NULL;
    CactiFrame blocked;
    std::thread grabber([&] { result = capture->grab(blocked, &grab_error); });
    // Only once the grab is asleep in poll(), so that this tests waking it, not skipping the wait.
    fake.wait_for_sleeping_polls(1);
    capture->unlock();
    grabber.join();
    CHECK(result == CACTI_GRAB_FLUSHING);
    CHECK(!grab_error && !blocked.buffer);

    // Still flushing, even with a frame ready.
    fake.release_frames(1);
    CactiFrame frame;
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_FLUSHING);
    CHECK(!error && !frame.buffer);
    CHECK(fake.frames_dequeued() == 0);

    capture->unlock_stop();
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
    CHECK(!error && frame.buffer);
    gst_buffer_unref(frame.buffer);

    // An unlock() undone by unlock_stop() leaves no FLUSHING behind: the grab waits out its timeout.
    capture.reset();
    s.timeout_ms = 30;
    capture = cacti_capture_new_v4l2(s, &fake, &error);
    CHECK(capture && capture->start(&error));
    capture->unlock();
    capture->unlock_stop();
    CHECK(capture->grab(frame, &error) == CACTI_GRAB_TIMEOUT);
    g_clear_error(&error);
    return 0;
}

/* An exposure sets manual exposure and then the absolute time in 100 µs units, rounded; the
   capture reports what the device reads back. A gain sets V4L2_CID_GAIN. Nothing asked, nothing set. */
static int controls()
{
    {
        FakeV4l2Device fake;
        CactiCaptureSettings s = fake_settings();
        s.exposure_us = 1260;
        s.gain = 7;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
        CHECK(capture && !error);
        const std::vector<std::pair<guint32, gint32>> expected = {
            {V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL}, {V4L2_CID_EXPOSURE_ABSOLUTE, 13}, {V4L2_CID_GAIN, 7}};
        CHECK(fake.controls_set == expected);
        CHECK(capture->exposure_us() == 1300);
    }
    {
        // A device without auto exposure is always manual; below one unit is one unit, not none.
        FakeV4l2Device fake;
        fake.controls.erase(V4L2_CID_EXPOSURE_AUTO);
        CactiCaptureSettings s = fake_settings();
        s.exposure_us = 20;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.controls_set.size() == 1);
        CHECK(fake.control_value(V4L2_CID_EXPOSURE_ABSOLUTE) == 1);
        CHECK(capture->exposure_us() == 100);
    }
    {
        FakeV4l2Device fake;
        fake.controls[V4L2_CID_EXPOSURE_ABSOLUTE].value = 42;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
        CHECK(capture && !error);
        CHECK(fake.controls_set.empty());
        CHECK(capture->exposure_us() == 4200);
    }
    {
        // Unknown: no exposure control and none asked.
        FakeV4l2Device fake;
        fake.controls.clear();
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
        CHECK(capture && !error);
        CHECK(capture->exposure_us() == 0);
    }
    return 0;
}

// An exposure or gain the device has no control for, or cannot reach, is a SETTINGS error naming it.
static int controls_missing()
{
    {
        FakeV4l2Device fake;
        fake.controls.erase(V4L2_CID_EXPOSURE_ABSOLUTE);
        CactiCaptureSettings s = fake_settings();
        s.exposure_us = 5000;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS,
                                {"\"/dev/video0\"", "V4L2_CID_EXPOSURE_ABSOLUTE"}));
        g_clear_error(&error);
        CHECK(fake.open_fd_count() == 0);
    }
    {
        FakeV4l2Device fake;
        fake.controls.erase(V4L2_CID_GAIN);
        CactiCaptureSettings s = fake_settings();
        s.gain = 3;
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS, {"\"/dev/video0\"", "V4L2_CID_GAIN"}));
        g_clear_error(&error);
    }
    {
        FakeV4l2Device fake;
        CactiCaptureSettings s = fake_settings();
        s.exposure_us = 2e6;  // 20000 units; the fake's maximum is 10000
        GError* error = NULL;
        CHECK(!cacti_capture_new_v4l2(s, &fake, &error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_SETTINGS,
                                {"\"/dev/video0\"", "20000", "V4L2_CID_EXPOSURE_ABSOLUTE"}));
        g_clear_error(&error);
    }
    return 0;
}

// V4L2 has no software trigger: the capture opens, but software_trigger() says so.
static int software_trigger()
{
    FakeV4l2Device fake;
    CactiCaptureSettings s = fake_settings();
    s.trigger = CACTI_TRIGGER_SOFTWARE;
    GError* error = NULL;
    std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(s, &fake, &error);
    CHECK(capture && !error);
    CHECK(!capture->software_trigger(&error));
    CHECK(gerror_is(error, GST_CORE_ERROR, GST_CORE_ERROR_NOT_IMPLEMENTED,
                   {"V4L2 has no software trigger", "trigger=gpio"}));
    g_clear_error(&error);
    return 0;
}

// Fewer buffers than asked are enough; none is an error that leaves nothing behind.
static int buffers()
{
    {
        FakeV4l2Device fake;
        fake.max_buffers = 1;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
        CHECK(capture && capture->start(&error));
        CHECK(fake.last_reqbufs_asked > 1 && fake.last_reqbufs_granted == 1);
        for (int k = 0; k < 3; ++k) {
            CactiFrame frame;
            CHECK(capture->grab(frame, &error) == CACTI_GRAB_OK);
            gst_buffer_unref(frame.buffer);
        }
    }
    {
        FakeV4l2Device fake;
        fake.max_buffers = 0;
        GError* error = NULL;
        std::unique_ptr<CactiCapture> capture = cacti_capture_new_v4l2(fake_settings(), &fake, &error);
        CHECK(capture && !error);
        CHECK(!capture->start(&error));
        CHECK(resource_error_is(error, GST_RESOURCE_ERROR_FAILED, {"\"/dev/video0\"", "no buffers"}));
        g_clear_error(&error);
        CHECK(fake.streamon_calls == 0);
        capture.reset();
        CHECK(fake.open_fd_count() == 0);
    }
    return 0;
}

int main(int argc, char** argv)
{
    return run_case(argc, argv,
                    {
                        {"open-missing", open_missing},
                        {"open-denied", open_denied},
                        {"not-capture", not_capture},
                        {"formats", formats},
                        {"format-unsupported", format_unsupported},
                        {"size-adjusted", size_adjusted},
                        {"crop", crop},
                        {"streaming", streaming},
                        {"streaming-16bit", streaming_16bit},
                        {"sequence", sequence},
                        {"short-read", short_read},
                        {"vanish", vanish},
                        {"timeout", timeout},
                        {"unlock", unlock},
                        {"controls", controls},
                        {"controls-missing", controls_missing},
                        {"software-trigger", software_trigger},
                        {"buffers", buffers},
                    });
}
