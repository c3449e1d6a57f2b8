// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The V4L2 capture backend of cactisrc: a single-planar video capture device streamed through
// memory-mapped buffers, with plain ioctls (no libv4l2: its format conversion would hide what the
// sensor delivers). Every V4L2 ioctl of the plugin is in this file, and every system call on the
// device goes through CactiV4l2Io, so that the tests can put a fake device behind it.

#include "gstcactiv4l2.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC(gst_cacti_v4l2_debug);
#define GST_CAT_DEFAULT gst_cacti_v4l2_debug

namespace {

// Enough buffers that the driver always has one to fill while cactisrc copies out another and
// downstream is briefly slow; a driver may grant fewer.
const guint32 kRequestedBuffers = 4;
// Larger frames than this are a driver answering nonsense, not a sensor.
const guint32 kMaxDimension = 1 << 16;

const char* const kDefaultDevice = "/dev/video0";

struct PixelFormatInfo
{
    CactiPixelFormat cacti;
    guint32 fourcc;
    GstVideoFormat video;
    gint bit_depth;
    gint bytes_per_pixel;
};

// Y12 is 12 bits in the low bits of a little-endian 16-bit word, so it is GRAY16_LE as Y16 is.
const PixelFormatInfo kPixelFormats[] = {
    {CACTI_PIXEL_MONO8, V4L2_PIX_FMT_GREY, GST_VIDEO_FORMAT_GRAY8, 8, 1},
    {CACTI_PIXEL_MONO12, V4L2_PIX_FMT_Y12, GST_VIDEO_FORMAT_GRAY16_LE, 12, 2},
    {CACTI_PIXEL_MONO16, V4L2_PIX_FMT_Y16, GST_VIDEO_FORMAT_GRAY16_LE, 16, 2},
};

const PixelFormatInfo* find_pixel_format(CactiPixelFormat format)
{
    for (const PixelFormatInfo& info : kPixelFormats)
        if (info.cacti == format)
            return &info;
    return NULL;
}

//! "GREY", "Y12", "YUYV": the fourcc as V4L2 spells it, without the padding blank.
std::string fourcc_name(guint32 fourcc)
{
    std::string name;
    for (int i = 0; i < 4; ++i) {
        const char c = (char)((fourcc >> (8 * i)) & 0xff);
        if (!g_ascii_isprint(c)) {
            gchar* hex = g_strdup_printf("0x%08x", fourcc);
            name = hex;
            g_free(hex);
            return name;
        }
        name += c;
    }
    while (!name.empty() && name.back() == ' ')
        name.pop_back();
    return name;
}

class SystemIo : public CactiV4l2Io
{
public:
    int open(const char* path, int flags) override { return ::open(path, flags); }
    int close(int fd) override { return ::close(fd); }
    int ioctl(int fd, unsigned long request, void* arg) override
    {
        // A signal must not turn into a failed setting or a lost frame.
        int r;
        do
            r = ::ioctl(fd, request, arg);
        while (r < 0 && errno == EINTR);
        return r;
    }
    void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) override
    {
        return ::mmap(addr, length, prot, flags, fd, offset);
    }
    int munmap(void* addr, size_t length) override { return ::munmap(addr, length); }
    int poll(struct pollfd* fds, nfds_t nfds, int timeout_ms) override { return ::poll(fds, nfds, timeout_ms); }
};

class V4l2Capture : public CactiCapture
{
public:
    V4l2Capture(const CactiCaptureSettings& settings, CactiV4l2Io* io)
        : settings_(settings), io_(io), device_(settings.camera.empty() ? kDefaultDevice : settings.camera)
    {
    }

    ~V4l2Capture() override
    {
        stop();
        if (fd_ >= 0)
            io_->close(fd_);
        if (wakeup_fd_ >= 0)
            ::close(wakeup_fd_);
    }

    V4l2Capture(const V4l2Capture&) = delete;
    V4l2Capture& operator=(const V4l2Capture&) = delete;

    gboolean open(GError** error)
    {
        pixel_ = find_pixel_format(settings_.format);
        if (!pixel_) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\": unknown pixel format %d", dev(), (int)settings_.format);
            return FALSE;
        }
        if (settings_.roi_x < 0 || settings_.roi_y < 0 || settings_.roi_width < 0 || settings_.roi_height < 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\": the region %d,%d %dx%d has a negative offset or size", dev(),
                        settings_.roi_x, settings_.roi_y, settings_.roi_width, settings_.roi_height);
            return FALSE;
        }
        // The wakeup is ours, not the device's: a real eventfd even when the device is a fake.
        wakeup_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
        if (wakeup_fd_ < 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_FAILED,
                        "V4L2 device \"%s\": cannot make the wakeup of its grab: %s", dev(), g_strerror(errno));
            return FALSE;
        }
        fd_ = io_->open(dev(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
        if (fd_ < 0) {
            const int saved_errno = errno;
            if (saved_errno == ENOENT)
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                            "V4L2 device \"%s\" does not exist", dev());
            else if (saved_errno == ENODEV || saved_errno == ENXIO)
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                            "V4L2 device \"%s\" has no device behind it: %s", dev(), g_strerror(saved_errno));
            else
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_READ_WRITE,
                            "Cannot open V4L2 device \"%s\": %s", dev(), g_strerror(saved_errno));
            return FALSE;
        }
        return check_capabilities(error) && set_format(error) && set_controls(error);
    }

    gint width() const override { return width_; }
    gint height() const override { return height_; }
    GstVideoFormat format() const override { return pixel_->video; }
    gint bit_depth() const override { return pixel_->bit_depth; }
    double exposure_us() const override { return exposure_us_; }

    gboolean start(GError** error) override
    {
        if (streaming_)
            return TRUE;
        v4l2_requestbuffers request;
        memset(&request, 0, sizeof request);
        request.count = kRequestedBuffers;
        request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        request.memory = V4L2_MEMORY_MMAP;
        if (io_->ioctl(fd_, VIDIOC_REQBUFS, &request) < 0)
            return fail_start(error, "cannot request memory-mapped buffers (VIDIOC_REQBUFS)", errno);
        buffers_requested_ = TRUE;
        if (request.count == 0)
            return fail_start(error, "granted no buffers (VIDIOC_REQBUFS)", 0);
        for (guint32 i = 0; i < request.count; ++i) {
            v4l2_buffer buffer = empty_buffer(i);
            if (io_->ioctl(fd_, VIDIOC_QUERYBUF, &buffer) < 0)
                return fail_start(error, "cannot query a buffer (VIDIOC_QUERYBUF)", errno);
            // Every row is copied out of the buffer; one shorter than a frame would be read past its end.
            if (buffer.length < frame_bytes_) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_FAILED,
                            "V4L2 device \"%s\" gave buffer %u of %u bytes for frames of %" G_GSIZE_FORMAT " bytes",
                            dev(), i, buffer.length, frame_bytes_);
                release_buffers();
                return FALSE;
            }
            void* data = io_->mmap(NULL, buffer.length, PROT_READ, MAP_SHARED, fd_, buffer.m.offset);
            if (data == MAP_FAILED)
                return fail_start(error, "cannot map a buffer", errno);
            mappings_.push_back(Mapping{data, buffer.length});
        }
        for (guint32 i = 0; i < request.count; ++i) {
            v4l2_buffer buffer = empty_buffer(i);
            if (io_->ioctl(fd_, VIDIOC_QBUF, &buffer) < 0)
                return fail_start(error, "cannot queue a buffer (VIDIOC_QBUF)", errno);
        }
        int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (io_->ioctl(fd_, VIDIOC_STREAMON, &type) < 0)
            return fail_start(error, "cannot start streaming (VIDIOC_STREAMON)", errno);
        streaming_ = TRUE;
        // The driver counts sequence numbers from 0 again after each VIDIOC_STREAMON.
        have_frame_id_ = FALSE;
        GST_INFO("%s: streaming %dx%d %s (%" G_GSIZE_FORMAT " bytes per line) in %u buffers", dev(), width_,
                 height_, fourcc_name(pixel_->fourcc).c_str(), stride_, request.count);
        return TRUE;
    }

    void stop() override
    {
        if (streaming_) {
            int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            // A vanished device refuses this with ENODEV; its buffers are released all the same.
            if (io_->ioctl(fd_, VIDIOC_STREAMOFF, &type) < 0)
                GST_DEBUG("%s: VIDIOC_STREAMOFF: %s", dev(), g_strerror(errno));
            streaming_ = FALSE;
        }
        release_buffers();
    }

    gboolean software_trigger(GError** error) override
    {
        g_set_error(error, GST_CORE_ERROR, GST_CORE_ERROR_NOT_IMPLEMENTED,
                    "V4L2 has no software trigger; use trigger=gpio or none (device \"%s\")", dev());
        return FALSE;
    }

    CactiGrabResult grab(CactiFrame& frame, GError** error) override
    {
        frame.buffer = NULL;
        if (!streaming_) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_FAILED,
                        "V4L2 device \"%s\" is not streaming: grab() before start()", dev());
            return CACTI_GRAB_ERROR;
        }
        const gint64 deadline = g_get_monotonic_time() + (gint64)settings_.timeout_ms * 1000;
        for (;;) {
            if (flushing_.load())
                return CACTI_GRAB_FLUSHING;
            const gint64 left_us = deadline - g_get_monotonic_time();
            // Rounded up, so that the last wait does not end just short of the deadline and spin.
            const int left_ms = left_us > 0 ? (int)std::min<gint64>((left_us + 999) / 1000, G_MAXINT) : 0;
            struct pollfd fds[2];
            fds[0].fd = fd_;
            fds[0].events = POLLIN;
            fds[0].revents = 0;
            fds[1].fd = wakeup_fd_;
            fds[1].events = POLLIN;
            fds[1].revents = 0;
            if (io_->poll(fds, 2, left_ms) < 0) {
                if (errno == EINTR)
                    continue;
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                            "Cannot wait for a frame from V4L2 device \"%s\": %s", dev(), g_strerror(errno));
                return CACTI_GRAB_ERROR;
            }
            if (fds[1].revents & POLLIN) {
                if (flushing_.load())
                    return CACTI_GRAB_FLUSHING;
                // Left over from an unlock() that unlock_stop() had already undone.
                drain_wakeup();
            }
            // vb2 reports POLLERR only when streaming broke or the device went away, since every
            // buffer but the one being copied stays queued.
            if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                            "V4L2 device \"%s\" vanished (poll reported %s)", dev(),
                            (fds[0].revents & POLLHUP) ? "a hang-up" : "an error");
                return CACTI_GRAB_ERROR;
            }
            if (fds[0].revents & POLLIN) {
                v4l2_buffer buffer = empty_buffer(0);
                if (io_->ioctl(fd_, VIDIOC_DQBUF, &buffer) == 0)
                    return take(buffer, frame, error);
                const int saved_errno = errno;
                // EAGAIN: the frame the poll saw was not ready after all; the wait goes on.
                if (saved_errno != EAGAIN && saved_errno != EINTR)
                    return dequeue_failed("dequeue a frame (VIDIOC_DQBUF)", saved_errno, error);
            }
            if (g_get_monotonic_time() >= deadline) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                            "No frame from V4L2 device \"%s\" within %u ms", dev(), settings_.timeout_ms);
                return CACTI_GRAB_TIMEOUT;
            }
        }
    }

    void unlock() override
    {
        flushing_.store(true);
        const guint64 one = 1;
        // Fails only when the counter would overflow, that is when a wakeup is pending anyway.
        if (::write(wakeup_fd_, &one, sizeof one) < 0)
            GST_DEBUG("%s: wakeup: %s", dev(), g_strerror(errno));
    }

    void unlock_stop() override
    {
        // Cleared before draining: an unlock() racing with this one then still leaves the capture
        // flushing, and a wakeup left in the eventfd is drained by the next grab().
        flushing_.store(false);
        drain_wakeup();
    }

private:
    struct Mapping
    {
        void* data;
        size_t length;
    };

    const char* dev() const { return device_.c_str(); }

    static v4l2_buffer empty_buffer(guint32 index)
    {
        v4l2_buffer buffer;
        memset(&buffer, 0, sizeof buffer);
        buffer.index = index;
        buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buffer.memory = V4L2_MEMORY_MMAP;
        return buffer;
    }

    void drain_wakeup()
    {
        guint64 count = 0;
        if (::read(wakeup_fd_, &count, sizeof count) < 0 && errno != EAGAIN)
            GST_DEBUG("%s: draining the wakeup: %s", dev(), g_strerror(errno));
    }

    gboolean check_capabilities(GError** error)
    {
        v4l2_capability cap;
        memset(&cap, 0, sizeof cap);
        if (io_->ioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "\"%s\" is not a V4L2 device (VIDIOC_QUERYCAP: %s)", dev(), g_strerror(errno));
            return FALSE;
        }
        // capabilities covers every node of the physical device; device_caps is this node's.
        const guint32 caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
        const char* missing = NULL;
        if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
            missing = (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE)
                          ? "single-planar video capture (V4L2_CAP_VIDEO_CAPTURE; it has only the multi-planar API)"
                          : "video capture (V4L2_CAP_VIDEO_CAPTURE)";
        else if (!(caps & V4L2_CAP_STREAMING))
            missing = "streaming I/O (V4L2_CAP_STREAMING)";
        if (missing) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" (%.32s) cannot be used: it lacks %s", dev(), (const char*)cap.card,
                        missing);
            return FALSE;
        }
        GST_DEBUG("%s: %.32s, driver %.16s", dev(), (const char*)cap.card, (const char*)cap.driver);
        return TRUE;
    }

    // Crops the sensor to the region's offset; 0 in @p width or @p height becomes the rest of the
    // sensor from the offset, as the cropping bounds give it.
    gboolean set_crop(guint32& width, guint32& height, GError** error)
    {
        v4l2_selection bounds;
        memset(&bounds, 0, sizeof bounds);
        bounds.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        bounds.target = V4L2_SEL_TGT_CROP_BOUNDS;
        if (io_->ioctl(fd_, VIDIOC_G_SELECTION, &bounds) < 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" cannot crop to the offset %d,%d (VIDIOC_G_SELECTION: %s)", dev(),
                        settings_.roi_x, settings_.roi_y, g_strerror(errno));
            return FALSE;
        }
        const gint64 rest_width = (gint64)bounds.r.width - settings_.roi_x;
        const gint64 rest_height = (gint64)bounds.r.height - settings_.roi_y;
        if (rest_width <= 0 || rest_height <= 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\": the offset %d,%d is outside its %ux%u sensor", dev(), settings_.roi_x,
                        settings_.roi_y, bounds.r.width, bounds.r.height);
            return FALSE;
        }
        if (width == 0)
            width = (guint32)rest_width;
        if (height == 0)
            height = (guint32)rest_height;
        v4l2_selection crop;
        memset(&crop, 0, sizeof crop);
        crop.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        crop.target = V4L2_SEL_TGT_CROP;
        crop.r.left = bounds.r.left + settings_.roi_x;
        crop.r.top = bounds.r.top + settings_.roi_y;
        crop.r.width = width;
        crop.r.height = height;
        const gint32 left = crop.r.left, top = crop.r.top;
        if (io_->ioctl(fd_, VIDIOC_S_SELECTION, &crop) < 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" refuses to crop to %ux%u at %d,%d (VIDIOC_S_SELECTION: %s)", dev(), width,
                        height, settings_.roi_x, settings_.roi_y, g_strerror(errno));
            return FALSE;
        }
        // A driver rounds the rectangle to what it can; a moved offset would be another region.
        if (crop.r.left != left || crop.r.top != top) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" cannot crop at %d,%d; it offers %d,%d", dev(), settings_.roi_x,
                        settings_.roi_y, crop.r.left - bounds.r.left, crop.r.top - bounds.r.top);
            return FALSE;
        }
        // Scaling is not asked for: the format takes the crop's size unless the region gave one.
        if (settings_.roi_width == 0)
            width = crop.r.width;
        if (settings_.roi_height == 0)
            height = crop.r.height;
        return TRUE;
    }

    gboolean set_format(GError** error)
    {
        const std::string asked_name = fourcc_name(pixel_->fourcc);
        guint32 asked_width = (guint32)settings_.roi_width, asked_height = (guint32)settings_.roi_height;
        const gboolean has_offset = settings_.roi_x != 0 || settings_.roi_y != 0;
        // Without an offset, an unset size keeps the device's current one.
        if (!has_offset && (asked_width == 0 || asked_height == 0)) {
            v4l2_format current;
            memset(&current, 0, sizeof current);
            current.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            if (io_->ioctl(fd_, VIDIOC_G_FMT, &current) < 0) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                            "Cannot read the format of V4L2 device \"%s\" (VIDIOC_G_FMT): %s", dev(),
                            g_strerror(errno));
                return FALSE;
            }
            if (asked_width == 0)
                asked_width = current.fmt.pix.width;
            if (asked_height == 0)
                asked_height = current.fmt.pix.height;
        }
        if (has_offset && !set_crop(asked_width, asked_height, error))
            return FALSE;

        v4l2_format format;
        memset(&format, 0, sizeof format);
        format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        format.fmt.pix.width = asked_width;
        format.fmt.pix.height = asked_height;
        format.fmt.pix.pixelformat = pixel_->fourcc;
        format.fmt.pix.field = V4L2_FIELD_NONE;
        if (io_->ioctl(fd_, VIDIOC_S_FMT, &format) < 0) {
            const int saved_errno = errno;
            g_set_error(error, GST_RESOURCE_ERROR,
                        saved_errno == EBUSY ? GST_RESOURCE_ERROR_BUSY : GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" refuses the format %s %ux%u (VIDIOC_S_FMT): %s", dev(),
                        asked_name.c_str(), asked_width, asked_height, g_strerror(saved_errno));
            return FALSE;
        }
        const v4l2_pix_format& pix = format.fmt.pix;
        // V4L2 drivers answer an unsupported pixel format with one of theirs instead of failing.
        if (pix.pixelformat != pixel_->fourcc) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" does not support %s; it offers %s", dev(), asked_name.c_str(),
                        fourcc_name(pix.pixelformat).c_str());
            return FALSE;
        }
        // The driver's size stands, as V4L2 means it to, unless the region asked for another one.
        if ((settings_.roi_width != 0 && pix.width != (guint32)settings_.roi_width) ||
            (settings_.roi_height != 0 && pix.height != (guint32)settings_.roi_height)) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" cannot capture %ux%u %s; it offers %ux%u", dev(), asked_width,
                        asked_height, asked_name.c_str(), pix.width, pix.height);
            return FALSE;
        }
        if (pix.width == 0 || pix.height == 0 || pix.width > kMaxDimension || pix.height > kMaxDimension) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" answered the impossible size %ux%u", dev(), pix.width, pix.height);
            return FALSE;
        }
        const gsize row_bytes = (gsize)pix.width * pixel_->bytes_per_pixel;
        const gsize stride = pix.bytesperline ? pix.bytesperline : row_bytes;
        const gsize last_row_end = stride * (pix.height - 1) + row_bytes;
        const gsize sizeimage = pix.sizeimage ? pix.sizeimage : stride * pix.height;
        if (stride < row_bytes || sizeimage < last_row_end) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" answered %u bytes per line and %u per frame for %ux%u %s, too few", dev(),
                        pix.bytesperline, pix.sizeimage, pix.width, pix.height, asked_name.c_str());
            return FALSE;
        }
        width_ = (gint)pix.width;
        height_ = (gint)pix.height;
        stride_ = stride;
        row_bytes_ = row_bytes;
        // A frame is complete when it holds every row. That is sizeimage for the raw gray formats;
        // a driver padding sizeimage beyond its rows must not make every frame look short.
        frame_bytes_ = std::min(sizeimage, stride * pix.height);
        GST_DEBUG("%s: format %s %ux%u, %u bytes per line, %u per frame", dev(), asked_name.c_str(), pix.width,
                  pix.height, pix.bytesperline, pix.sizeimage);
        return TRUE;
    }

    /* Looks @p id up. FALSE with @p error set when the device fails the query; otherwise TRUE,
       with @p present telling whether the device has the control and it is not disabled. */
    gboolean query_control(guint32 id, v4l2_queryctrl& query, gboolean& present, GError** error)
    {
        memset(&query, 0, sizeof query);
        query.id = id;
        present = FALSE;
        if (io_->ioctl(fd_, VIDIOC_QUERYCTRL, &query) < 0) {
            if (errno == EINVAL)
                return TRUE;
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "Cannot query the controls of V4L2 device \"%s\" (VIDIOC_QUERYCTRL): %s", dev(),
                        g_strerror(errno));
            return FALSE;
        }
        present = !(query.flags & V4L2_CTRL_FLAG_DISABLED);
        return TRUE;
    }

    //! Sets a control that must be there; @p name is how a user finds it (v4l2-ctl's name and the CID).
    gboolean set_required_control(guint32 id, const char* name, gint64 value, GError** error)
    {
        v4l2_queryctrl query;
        gboolean present = FALSE;
        if (!query_control(id, query, present, error))
            return FALSE;
        if (!present) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" has no control %s", dev(), name);
            return FALSE;
        }
        if (value < query.minimum || value > query.maximum) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\": %" G_GINT64_FORMAT " is outside the range %d..%d of control %s", dev(),
                        value, query.minimum, query.maximum, name);
            return FALSE;
        }
        return set_control(id, name, (gint32)value, error);
    }

    gboolean set_control(guint32 id, const char* name, gint32 value, GError** error)
    {
        v4l2_control control;
        memset(&control, 0, sizeof control);
        control.id = id;
        control.value = value;
        if (io_->ioctl(fd_, VIDIOC_S_CTRL, &control) < 0) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                        "V4L2 device \"%s\" refuses %d for control %s: %s", dev(), value, name, g_strerror(errno));
            return FALSE;
        }
        GST_DEBUG("%s: %s = %d", dev(), name, value);
        return TRUE;
    }

    gboolean set_controls(GError** error)
    {
        if (settings_.exposure_us > 0) {
            const double units = std::round(settings_.exposure_us / 100.0);
            if (!(units <= G_MAXINT32)) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                            "V4L2 device \"%s\": an exposure of %g µs is out of reach", dev(), settings_.exposure_us);
                return FALSE;
            }
            // Automatic exposure would overrule the absolute time; devices without it are always manual.
            v4l2_queryctrl query;
            gboolean has_auto = FALSE;
            if (!query_control(V4L2_CID_EXPOSURE_AUTO, query, has_auto, error))
                return FALSE;
            if (has_auto && !set_control(V4L2_CID_EXPOSURE_AUTO, "auto_exposure (V4L2_CID_EXPOSURE_AUTO)",
                                         V4L2_EXPOSURE_MANUAL, error))
                return FALSE;
            // V4L2 counts exposure in 100 µs; anything shorter is the shortest step, not no exposure.
            const gint64 value = std::max<gint64>(1, (gint64)units);
            if (!set_required_control(V4L2_CID_EXPOSURE_ABSOLUTE,
                                      "exposure_time_absolute (V4L2_CID_EXPOSURE_ABSOLUTE)", value, error))
                return FALSE;
        }
        if (settings_.gain >= 0) {
            const double gain = std::round(settings_.gain);
            if (!(gain <= G_MAXINT32)) {
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_SETTINGS,
                            "V4L2 device \"%s\": a gain of %g is out of reach", dev(), settings_.gain);
                return FALSE;
            }
            if (!set_required_control(V4L2_CID_GAIN, "gain (V4L2_CID_GAIN)", (gint64)gain, error))
                return FALSE;
        }
        // What the device made of the request, which cactisrc reports (the driver may clamp or round).
        v4l2_control exposure;
        memset(&exposure, 0, sizeof exposure);
        exposure.id = V4L2_CID_EXPOSURE_ABSOLUTE;
        if (io_->ioctl(fd_, VIDIOC_G_CTRL, &exposure) == 0)
            exposure_us_ = exposure.value * 100.0;
        else
            exposure_us_ = settings_.exposure_us > 0 ? settings_.exposure_us : 0;
        return TRUE;
    }

    gboolean fail_start(GError** error, const char* what, int error_number)
    {
        g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_FAILED, "V4L2 device \"%s\" %s%s%s", dev(), what,
                    error_number ? ": " : "", error_number ? g_strerror(error_number) : "");
        stop();
        return FALSE;
    }

    void release_buffers()
    {
        // vb2 refuses to free buffers that are still mapped, so the mappings go first.
        for (const Mapping& m : mappings_)
            if (io_->munmap(m.data, m.length) < 0)
                GST_WARNING("%s: munmap: %s", dev(), g_strerror(errno));
        mappings_.clear();
        if (buffers_requested_) {
            v4l2_requestbuffers request;
            memset(&request, 0, sizeof request);
            request.count = 0;
            request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            request.memory = V4L2_MEMORY_MMAP;
            if (io_->ioctl(fd_, VIDIOC_REQBUFS, &request) < 0)
                GST_DEBUG("%s: freeing the buffers: %s", dev(), g_strerror(errno));
            buffers_requested_ = FALSE;
        }
    }

    CactiGrabResult dequeue_failed(const char* what, int error_number, GError** error)
    {
        if (error_number == ENODEV)
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ, "V4L2 device \"%s\" vanished: %s", dev(),
                        g_strerror(error_number));
        else
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ, "V4L2 device \"%s\": cannot %s: %s",
                        dev(), what, g_strerror(error_number));
        return CACTI_GRAB_ERROR;
    }

    //! The 32-bit sequence number as a 64-bit count; sequence numbers only grow while streaming.
    guint64 unwrap(guint32 sequence)
    {
        if (!have_frame_id_)
            frame_id_ = sequence;
        else
            frame_id_ += (guint32)(sequence - (guint32)frame_id_);
        have_frame_id_ = TRUE;
        return frame_id_;
    }

    GstBuffer* copy_frame(const guint8* data)
    {
        GstBuffer* out = gst_buffer_new_allocate(NULL, row_bytes_ * height_, NULL);
        if (stride_ == row_bytes_) {
            gst_buffer_fill(out, 0, data, row_bytes_ * height_);
            return out;
        }
        GstMapInfo map;
        if (!gst_buffer_map(out, &map, GST_MAP_WRITE)) {
            gst_buffer_unref(out);
            return NULL;
        }
        for (gint y = 0; y < height_; ++y)
            memcpy(map.data + y * row_bytes_, data + y * stride_, row_bytes_);
        gst_buffer_unmap(out, &map);
        return out;
    }

    CactiGrabResult take(const v4l2_buffer& buffer, CactiFrame& frame, GError** error)
    {
        if (buffer.index >= mappings_.size()) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                        "V4L2 device \"%s\" returned buffer %u, but it has only %" G_GSIZE_FORMAT, dev(), buffer.index,
                        mappings_.size());
            return CACTI_GRAB_ERROR;
        }
        frame.frame_id = unwrap(buffer.sequence);
        if (buffer.timestamp.tv_sec != 0 || buffer.timestamp.tv_usec != 0)
            frame.device_time = GST_TIMEVAL_TO_TIME(buffer.timestamp);
        const gboolean complete = !(buffer.flags & V4L2_BUF_FLAG_ERROR) && buffer.bytesused >= frame_bytes_;
        GstBuffer* out = complete ? copy_frame((const guint8*)mappings_[buffer.index].data) : NULL;
        // Back to the driver at once: while it is out, the driver has one buffer fewer to fill.
        v4l2_buffer requeue = empty_buffer(buffer.index);
        if (io_->ioctl(fd_, VIDIOC_QBUF, &requeue) < 0) {
            const int saved_errno = errno;
            if (out)
                gst_buffer_unref(out);
            return dequeue_failed("requeue a buffer (VIDIOC_QBUF)", saved_errno, error);
        }
        if (!complete) {
            GST_DEBUG("%s: frame %" G_GUINT64_FORMAT " lost: %u of %" G_GSIZE_FORMAT " bytes, flags 0x%x", dev(),
                      frame.frame_id, buffer.bytesused, frame_bytes_, buffer.flags);
            return CACTI_GRAB_LOST;
        }
        if (!out) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_READ,
                        "V4L2 device \"%s\": cannot map a buffer to copy frame %" G_GUINT64_FORMAT " into", dev(),
                        frame.frame_id);
            return CACTI_GRAB_ERROR;
        }
        frame.buffer = out;
        return CACTI_GRAB_OK;
    }

    CactiCaptureSettings settings_;
    CactiV4l2Io* io_;
    std::string device_;
    const PixelFormatInfo* pixel_ = NULL;
    int fd_ = -1;
    int wakeup_fd_ = -1;
    gint width_ = 0, height_ = 0;
    gsize stride_ = 0, row_bytes_ = 0, frame_bytes_ = 0;
    double exposure_us_ = 0;
    std::vector<Mapping> mappings_;
    gboolean buffers_requested_ = FALSE;
    gboolean streaming_ = FALSE;
    std::atomic<bool> flushing_{false};
    gboolean have_frame_id_ = FALSE;
    guint64 frame_id_ = 0;
};

}  // namespace

CactiV4l2Io* cacti_v4l2_system_io()
{
    static SystemIo io;
    return &io;
}

std::unique_ptr<CactiCapture> cacti_capture_new_v4l2(const CactiCaptureSettings& settings, CactiV4l2Io* io,
                                                     GError** error)
{
    static gsize debug_once = 0;
    if (g_once_init_enter(&debug_once)) {
        GST_DEBUG_CATEGORY_INIT(gst_cacti_v4l2_debug, "cactiv4l2", 0, "cacti V4L2 capture");
        g_once_init_leave(&debug_once, 1);
    }
    if (!io) {
        g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_FAILED,
                    "V4L2 device \"%s\": no system-call interface given", settings.camera.c_str());
        return NULL;
    }
    std::unique_ptr<V4l2Capture> capture(new V4l2Capture(settings, io));
    if (!capture->open(error))
        return NULL;
    return std::unique_ptr<CactiCapture>(capture.release());
}
