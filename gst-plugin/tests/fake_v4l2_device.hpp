// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// A fake V4L2 capture device behind the CactiV4l2Io seam of gstcactiv4l2.h, speaking enough of
// the ioctl protocol (single-planar capture, MMAP streaming, selection, controls) for the V4L2
// backend and cactisrc to run against it, with knobs for what a real device does wrong.
//
// Use: set the knobs, hand the fake to cacti_capture_new_v4l2() (or to cactisrc under
// CACTI_V4L2_IO_DATA_KEY), then read what it saw. The knobs are plain members, read by the fake
// under its lock; set them before the capture opens the device. While another thread streams,
// change the device only through release_frames() and vanish_now(), and read what it saw only
// through the accessor methods (they take the lock); the plain counters are for after the
// streaming thread has stopped.
//
// Frames are made on demand: whenever streaming, with a buffer queued and frame_limit not
// reached, the next frame is ready at once. Frame k (counted from 0 since the fake was made, over
// every streaming run) carries sequence_of(k) and the pixels fill writes (ramp() by default).

#ifndef FAKE_V4L2_DEVICE_HPP
#define FAKE_V4L2_DEVICE_HPP

#include <linux/videodev2.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <glib.h>

#include "gstcactiv4l2.h"

class FakeV4l2Device : public CactiV4l2Io
{
public:
    struct Control
    {
        gint32 minimum, maximum, value;
    };

    // ---- Knobs --------------------------------------------------------------------------------

    //! The only path open() finds; any other is ENOENT.
    std::string path = "/dev/video0";
    //! When non-zero, open() of path fails with this errno (EACCES, EBUSY, ...).
    int open_errno = 0;
    guint32 capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING | V4L2_CAP_DEVICE_CAPS;
    guint32 device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
    //! What S_FMT accepts; an unsupported pixelformat is answered with the first (as drivers do).
    std::vector<guint32> pixel_formats = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y12, V4L2_PIX_FMT_Y16};
    //! The format G_FMT gives before any S_FMT.
    guint32 initial_width = 64, initial_height = 48, initial_pixelformat = V4L2_PIX_FMT_GREY;
    /* Sizes S_FMT accepts. With discrete_sizes empty: any size up to max_width × max_height, the
       width rounded down to a multiple of width_step. Otherwise the nearest of discrete_sizes. */
    guint32 width_step = 1, max_width = 4096, max_height = 4096;
    std::vector<std::pair<guint32, guint32>> discrete_sizes;
    //! Bytes at the end of every line, beyond the pixels (bytesperline = width × bytes per pixel + this).
    guint32 line_padding = 0;
    //! REQBUFS grants at most this many buffers (0: none).
    guint32 max_buffers = 8;
    //! G_SELECTION / S_SELECTION on V4L2_SEL_TGT_CROP work; otherwise they fail with EINVAL.
    bool can_crop = true;
    v4l2_rect crop_bounds = {0, 0, 640, 480};
    //! S_SELECTION rounds the crop's width and height down to a multiple of this.
    guint32 crop_step = 1;
    //! The controls there are, by V4L2_CID_*: remove one to make a device that lacks it.
    std::map<guint32, Control> controls = {
        {V4L2_CID_EXPOSURE_AUTO, {0, 3, V4L2_EXPOSURE_APERTURE_PRIORITY}},
        {V4L2_CID_EXPOSURE_ABSOLUTE, {1, 10000, 100}},
        {V4L2_CID_GAIN, {0, 255, 16}},
    };
    //! The 32-bit sequence number frame k carries; skip or wrap it to make gaps.
    std::function<guint32(guint64)> sequence_of = [](guint64 k) { return (guint32)k; };
    //! Writes frame k's image (@p format says the size and bytesperline); ramp() when empty.
    std::function<void(guint64 k, guint8* data, const v4l2_pix_format& format)> fill;
    //! Frames that come short (bytesused = half of sizeimage), and with V4L2_BUF_FLAG_ERROR.
    std::set<guint64> short_frames, error_frames;
    //! Frames made before the device goes silent; release_frames() adds more.
    guint64 frame_limit = G_MAXUINT64;
    //! The device vanishes (ENODEV) once this many frames were dequeued.
    guint64 vanish_after_frames = G_MAXUINT64;
    //! A vanished device's poll() says POLLERR|POLLHUP|POLLPRI, as the kernel does for an unplugged
    //! one; false: only POLLIN, so that the reader learns it from DQBUF's ENODEV.
    bool vanish_reports_pollerr = true;

    // ---- What it saw (plain: read when no other thread uses the fake) --------------------------

    int open_calls = 0, last_open_flags = 0;
    int qbuf_calls = 0, dqbuf_calls = 0, streamon_calls = 0, streamoff_calls = 0, reqbufs_calls = 0;
    int s_fmt_calls = 0, s_selection_calls = 0, s_ctrl_calls = 0;
    //! The last S_FMT as the caller asked it, before the fake adjusted it.
    v4l2_format last_s_fmt = {};
    //! The last S_SELECTION rectangle as asked.
    v4l2_rect last_crop = {};
    //! Every successful S_CTRL in order: (id, value).
    std::vector<std::pair<guint32, gint32>> controls_set;
    //! The count of the last REQBUFS as asked, and as granted.
    guint32 last_reqbufs_asked = 0, last_reqbufs_granted = 0;
    //! g_get_monotonic_time() of every DQBUF that gave a frame, frame k at [k]: what a trigger must precede.
    std::vector<gint64> dequeue_times_us;

    FakeV4l2Device() {}
    FakeV4l2Device(const FakeV4l2Device&) = delete;
    FakeV4l2Device& operator=(const FakeV4l2Device&) = delete;

    ~FakeV4l2Device() override
    {
        for (int fd : fds_)
            ::close(fd);
    }

    // ---- Thread-safe accessors and actions -----------------------------------------------------

    //! The pixel value ramp() writes at (x, y) of frame k: different in every frame, row and column.
    static guint32 ramp(guint64 k, guint32 x, guint32 y, guint32 pixelformat)
    {
        const guint32 mask = pixelformat == V4L2_PIX_FMT_Y12 ? 0xfff : bytes_per_pixel(pixelformat) == 2 ? 0xffff : 0xff;
        return (guint32)((k * 997 + x * 17 + y * 131) & mask);
    }

    static guint32 bytes_per_pixel(guint32 pixelformat)
    {
        switch (pixelformat) {
        case V4L2_PIX_FMT_Y12:
        case V4L2_PIX_FMT_Y16:
        case V4L2_PIX_FMT_YUYV:
            return 2;
        default:
            return 1;
        }
    }

    //! Lets @p n more frames out of a silent device, waking a poll() that waits for them.
    void release_frames(guint64 n)
    {
        std::lock_guard<std::mutex> lock(mutex_);
        frame_limit = frame_limit > G_MAXUINT64 - n ? G_MAXUINT64 : frame_limit + n;
        ring_locked();
    }

    //! Unplugs the device now.
    void vanish_now()
    {
        std::lock_guard<std::mutex> lock(mutex_);
        gone_ = true;
        ring_locked();
    }

    //! Waits until @p n poll() calls have gone to sleep on a device with no frame ready.
    void wait_for_sleeping_polls(int n)
    {
        std::unique_lock<std::mutex> lock(mutex_);
        sleeping_cv_.wait(lock, [&] { return sleeping_polls_ >= n; });
    }

    int open_fd_count() const { return locked([&] { return (int)fds_.size(); }); }
    bool streaming() const { return locked([&] { return streaming_; }); }
    //! Buffers that exist (after REQBUFS), are mapped, and that the application holds (dequeued).
    int buffer_count() const { return locked([&] { return (int)buffers_.size(); }); }
    int mapped_count() const
    {
        return locked([&] {
            int n = 0;
            for (const Buffer& b : buffers_)
                n += b.mappings;
            return n;
        });
    }
    int held_by_app() const
    {
        return locked([&] {
            int n = 0;
            for (const Buffer& b : buffers_)
                n += !b.queued;
            return n;
        });
    }
    guint64 frames_dequeued() const { return locked([&] { return next_frame_; }); }
    gint32 control_value(guint32 id) const
    {
        return locked([&] {
            auto it = controls.find(id);
            return it == controls.end() ? -1 : it->second.value;
        });
    }
    v4l2_pix_format current_format() const
    {
        return locked([&] {
            ensure_format_locked();
            return format_;
        });
    }

    // ---- CactiV4l2Io ---------------------------------------------------------------------------

    int open(const char* p, int flags) override
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ++open_calls;
        last_open_flags = flags;
        if (!p || path != p)
            return fail(ENOENT);
        if (open_errno)
            return fail(open_errno);
        // A real fd, so that poll() can sleep on it together with the caller's own fds.
        const int fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
        if (fd < 0)
            return -1;
        fds_.insert(fd);
        return fd;
    }

    int close(int fd) override
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!fds_.erase(fd))
            return fail(EBADF);
        return ::close(fd);
    }

    int ioctl(int fd, unsigned long request, void* arg) override
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!fds_.count(fd))
            return fail(EBADF);
        if (!arg)
            return fail(EFAULT);
        ensure_format_locked();
        switch (request) {
        case VIDIOC_QUERYCAP:
            return querycap(*(v4l2_capability*)arg);
        case VIDIOC_G_FMT:
            return g_fmt(*(v4l2_format*)arg);
        case VIDIOC_S_FMT:
            return s_fmt(*(v4l2_format*)arg);
        case VIDIOC_G_SELECTION:
            return g_selection(*(v4l2_selection*)arg);
        case VIDIOC_S_SELECTION:
            return s_selection(*(v4l2_selection*)arg);
        case VIDIOC_QUERYCTRL:
            return queryctrl(*(v4l2_queryctrl*)arg);
        case VIDIOC_G_CTRL:
            return g_ctrl(*(v4l2_control*)arg);
        case VIDIOC_S_CTRL:
            return s_ctrl(*(v4l2_control*)arg);
        case VIDIOC_REQBUFS:
            return reqbufs(*(v4l2_requestbuffers*)arg);
        case VIDIOC_QUERYBUF:
            return querybuf(*(v4l2_buffer*)arg);
        case VIDIOC_QBUF:
            return qbuf(*(v4l2_buffer*)arg);
        case VIDIOC_DQBUF:
            return dqbuf(*(v4l2_buffer*)arg);
        case VIDIOC_STREAMON:
            return streamon(*(int*)arg);
        case VIDIOC_STREAMOFF:
            return streamoff(*(int*)arg);
        default:
            return fail(ENOTTY);
        }
    }

    void* mmap(void* /*addr*/, size_t length, int prot, int flags, int fd, off_t offset) override
    {
        std::lock_guard<std::mutex> lock(mutex_);
        errno = 0;
        if (!fds_.count(fd))
            errno = EBADF;
        else if (gone_)
            errno = ENODEV;
        else if (!(flags & MAP_SHARED) || !(prot & PROT_READ))
            errno = EINVAL;
        if (errno)
            return MAP_FAILED;
        for (Buffer& b : buffers_)
            if (b.offset == (guint32)offset && length <= b.memory.size() && length > 0) {
                ++b.mappings;
                return b.memory.data();
            }
        errno = EINVAL;
        return MAP_FAILED;
    }

    int munmap(void* addr, size_t /*length*/) override
    {
        std::lock_guard<std::mutex> lock(mutex_);
        for (Buffer& b : buffers_)
            if (b.memory.data() == addr && b.mappings > 0) {
                --b.mappings;
                return 0;
            }
        return fail(EINVAL);
    }

    /* The fake's fds answer from the device's state; every other fd (the capture's wakeup) goes
       to the real ::poll, in the same wait. */
    int poll(struct pollfd* fds, nfds_t nfds, int timeout_ms) override
    {
        const gint64 deadline = timeout_ms < 0 ? -1 : g_get_monotonic_time() + (gint64)timeout_ms * 1000;
        std::vector<struct pollfd> real(fds, fds + nfds);
        for (;;) {
            int own_ready = 0;
            {
                std::lock_guard<std::mutex> lock(mutex_);
                update_gone_locked();
                for (nfds_t i = 0; i < nfds; ++i) {
                    real[i].revents = 0;
                    if (!fds_.count(fds[i].fd))
                        continue;
                    fds[i].revents = device_revents_locked(fds[i].events);
                    own_ready += fds[i].revents != 0;
                    // The doorbell: release_frames() or vanish_now() from another thread.
                    real[i].events = POLLIN;
                }
            }
            int wait_ms = 0;
            if (!own_ready) {
                wait_ms = deadline < 0 ? -1 : (int)std::max<gint64>(0, (deadline - g_get_monotonic_time() + 999) / 1000);
                if (wait_ms != 0) {
                    std::lock_guard<std::mutex> lock(mutex_);
                    ++sleeping_polls_;
                    sleeping_cv_.notify_all();
                }
            }
            if (::poll(real.data(), nfds, wait_ms) < 0)
                return -1;
            bool rang = false;
            int ready = 0;
            {
                std::lock_guard<std::mutex> lock(mutex_);
                for (nfds_t i = 0; i < nfds; ++i) {
                    if (fds_.count(fds[i].fd)) {
                        if (real[i].revents & POLLIN) {
                            guint64 count;
                            if (::read(fds[i].fd, &count, sizeof count) < 0 && errno != EAGAIN)
                                return -1;
                            rang = true;
                        }
                    } else {
                        fds[i].revents = real[i].revents;
                    }
                    ready += fds[i].revents != 0;
                }
            }
            if (ready > 0)
                return ready;
            if (!rang && wait_ms == 0 && own_ready == 0)
                return 0;
        }
    }

private:
    struct Buffer
    {
        std::vector<guint8> memory;
        guint32 offset = 0;
        bool queued = false;
        int mappings = 0;
    };

    template <typename F>
    auto locked(F f) const -> decltype(f())
    {
        std::lock_guard<std::mutex> lock(mutex_);
        return f();
    }

    static int fail(int error_number)
    {
        errno = error_number;
        return -1;
    }

    void ring_locked()
    {
        const guint64 one = 1;
        for (int fd : fds_)
            if (::write(fd, &one, sizeof one) < 0) {
                // Full only when a ring is already pending, which is all a ring has to achieve.
            }
    }

    /* The device goes when the reader next looks for a frame (poll, DQBUF) after the last one,
       not at once: the last frame's requeue still succeeds, as it would on a real device. */
    void update_gone_locked()
    {
        if (next_frame_ >= vanish_after_frames)
            gone_ = true;
    }

    void ensure_format_locked() const
    {
        if (format_.width)
            return;
        format_.width = initial_width;
        format_.height = initial_height;
        format_.pixelformat = initial_pixelformat;
        finish_format(format_);
    }

    void finish_format(v4l2_pix_format& f) const
    {
        f.field = V4L2_FIELD_NONE;
        f.bytesperline = f.width * bytes_per_pixel(f.pixelformat) + line_padding;
        f.sizeimage = f.bytesperline * f.height;
        f.colorspace = V4L2_COLORSPACE_RAW;
    }

    bool frame_ready_locked() const
    {
        if (!streaming_ || gone_ || next_frame_ >= frame_limit)
            return false;
        for (const Buffer& b : buffers_)
            if (b.queued)
                return true;
        return false;
    }

    short device_revents_locked(short events) const
    {
        if (gone_)
            return vanish_reports_pollerr ? (short)(POLLERR | POLLHUP | POLLPRI) : (short)(POLLIN & events);
        // vb2 answers a poll on a queue that is not streaming with POLLERR.
        if (!streaming_)
            return POLLERR;
        return frame_ready_locked() ? (short)((POLLIN | POLLRDNORM) & events) : (short)0;
    }

    int querycap(v4l2_capability& cap)
    {
        memset(&cap, 0, sizeof cap);
        g_strlcpy((char*)cap.driver, "fake", sizeof cap.driver);
        g_strlcpy((char*)cap.card, "Fake V4L2 camera", sizeof cap.card);
        g_strlcpy((char*)cap.bus_info, "platform:fake", sizeof cap.bus_info);
        cap.version = 0x060100;
        cap.capabilities = capabilities;
        cap.device_caps = device_caps;
        return 0;
    }

    int g_fmt(v4l2_format& f)
    {
        if (gone_)
            return fail(ENODEV);
        if (f.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        f.fmt.pix = format_;
        return 0;
    }

    int s_fmt(v4l2_format& f)
    {
        ++s_fmt_calls;
        last_s_fmt = f;
        if (gone_)
            return fail(ENODEV);
        if (f.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        if (streaming_ || !buffers_.empty())
            return fail(EBUSY);
        v4l2_pix_format pix;
        memset(&pix, 0, sizeof pix);
        pix.pixelformat = std::find(pixel_formats.begin(), pixel_formats.end(), f.fmt.pix.pixelformat) !=
                                  pixel_formats.end()
                              ? f.fmt.pix.pixelformat
                              : (pixel_formats.empty() ? initial_pixelformat : pixel_formats.front());
        if (discrete_sizes.empty()) {
            const guint32 step = std::max<guint32>(1, width_step);
            pix.width = std::max(step, std::min(f.fmt.pix.width, max_width) / step * step);
            pix.height = std::max<guint32>(1, std::min(f.fmt.pix.height, max_height));
        } else {
            gint64 best = G_MAXINT64;
            for (const auto& size : discrete_sizes) {
                const gint64 distance = std::llabs((gint64)size.first - f.fmt.pix.width) +
                                        std::llabs((gint64)size.second - f.fmt.pix.height);
                if (distance < best) {
                    best = distance;
                    pix.width = size.first;
                    pix.height = size.second;
                }
            }
        }
        finish_format(pix);
        format_ = pix;
        f.fmt.pix = pix;
        return 0;
    }

    int g_selection(v4l2_selection& s)
    {
        if (!can_crop || s.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        switch (s.target) {
        case V4L2_SEL_TGT_CROP_BOUNDS:
        case V4L2_SEL_TGT_CROP_DEFAULT:
            s.r = crop_bounds;
            return 0;
        case V4L2_SEL_TGT_CROP:
            s.r = crop_.width ? crop_ : crop_bounds;
            return 0;
        default:
            return fail(EINVAL);
        }
    }

    int s_selection(v4l2_selection& s)
    {
        ++s_selection_calls;
        if (s.type == V4L2_BUF_TYPE_VIDEO_CAPTURE && s.target == V4L2_SEL_TGT_CROP)
            last_crop = s.r;
        if (!can_crop || s.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || s.target != V4L2_SEL_TGT_CROP)
            return fail(EINVAL);
        if (streaming_)
            return fail(EBUSY);
        // Kept inside the bounds, as a driver does.
        v4l2_rect r = s.r;
        const gint64 right = (gint64)crop_bounds.left + crop_bounds.width;
        const gint64 bottom = (gint64)crop_bounds.top + crop_bounds.height;
        r.left = (gint32)std::min<gint64>(std::max<gint64>(r.left, crop_bounds.left), right - 1);
        r.top = (gint32)std::min<gint64>(std::max<gint64>(r.top, crop_bounds.top), bottom - 1);
        r.width = (guint32)std::max<gint64>(1, std::min<gint64>(r.width, right - r.left));
        r.height = (guint32)std::max<gint64>(1, std::min<gint64>(r.height, bottom - r.top));
        const guint32 step = std::max<guint32>(1, crop_step);
        r.width = std::max(step, r.width / step * step);
        r.height = std::max(step, r.height / step * step);
        crop_ = r;
        s.r = r;
        return 0;
    }

    int queryctrl(v4l2_queryctrl& q)
    {
        auto it = controls.find(q.id);
        if (it == controls.end())
            return fail(EINVAL);
        const guint32 id = q.id;
        memset(&q, 0, sizeof q);
        q.id = id;
        q.type = id == V4L2_CID_EXPOSURE_AUTO ? V4L2_CTRL_TYPE_MENU : V4L2_CTRL_TYPE_INTEGER;
        g_strlcpy((char*)q.name, "fake control", sizeof q.name);
        q.minimum = it->second.minimum;
        q.maximum = it->second.maximum;
        q.step = 1;
        q.default_value = it->second.value;
        return 0;
    }

    int g_ctrl(v4l2_control& c)
    {
        if (gone_)
            return fail(ENODEV);
        auto it = controls.find(c.id);
        if (it == controls.end())
            return fail(EINVAL);
        c.value = it->second.value;
        return 0;
    }

    int s_ctrl(v4l2_control& c)
    {
        ++s_ctrl_calls;
        if (gone_)
            return fail(ENODEV);
        auto it = controls.find(c.id);
        if (it == controls.end())
            return fail(EINVAL);
        if (c.value < it->second.minimum || c.value > it->second.maximum)
            return fail(ERANGE);
        it->second.value = c.value;
        controls_set.emplace_back(c.id, c.value);
        return 0;
    }

    int reqbufs(v4l2_requestbuffers& r)
    {
        ++reqbufs_calls;
        last_reqbufs_asked = r.count;
        if (gone_)
            return fail(ENODEV);
        if (r.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r.memory != V4L2_MEMORY_MMAP)
            return fail(EINVAL);
        if (streaming_)
            return fail(EBUSY);
        for (const Buffer& b : buffers_)
            if (b.mappings)
                return fail(EBUSY);
        buffers_.clear();
        const guint32 granted = std::min(r.count, max_buffers);
        buffers_.resize(granted);
        for (guint32 i = 0; i < granted; ++i) {
            // Rounded up to a page, as a driver's buffers are.
            buffers_[i].memory.assign((format_.sizeimage + 4095) / 4096 * 4096, 0);
            buffers_[i].offset = i * 0x100000u;
        }
        r.count = granted;
        last_reqbufs_granted = granted;
        return 0;
    }

    int querybuf(v4l2_buffer& b)
    {
        if (gone_)
            return fail(ENODEV);
        if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP || b.index >= buffers_.size())
            return fail(EINVAL);
        const Buffer& buffer = buffers_[b.index];
        b.length = (guint32)buffer.memory.size();
        b.m.offset = buffer.offset;
        b.flags = (buffer.queued ? V4L2_BUF_FLAG_QUEUED : 0) | (buffer.mappings ? V4L2_BUF_FLAG_MAPPED : 0);
        return 0;
    }

    int qbuf(v4l2_buffer& b)
    {
        ++qbuf_calls;
        if (gone_)
            return fail(ENODEV);
        if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP || b.index >= buffers_.size() ||
            buffers_[b.index].queued)
            return fail(EINVAL);
        buffers_[b.index].queued = true;
        queue_.push_back(b.index);
        return 0;
    }

    int dqbuf(v4l2_buffer& b)
    {
        ++dqbuf_calls;
        update_gone_locked();
        if (gone_)
            return fail(ENODEV);
        if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP || !streaming_)
            return fail(EINVAL);
        if (!frame_ready_locked())
            return fail(EAGAIN);
        const guint32 index = queue_.front();
        queue_.pop_front();
        Buffer& buffer = buffers_[index];
        buffer.queued = false;
        const guint64 k = next_frame_++;
        if (fill)
            fill(k, buffer.memory.data(), format_);
        else
            fill_ramp(k, buffer.memory.data());
        memset(&b, 0, sizeof b);
        b.index = index;
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.length = (guint32)buffer.memory.size();
        b.m.offset = buffer.offset;
        b.bytesused = short_frames.count(k) ? format_.sizeimage / 2 : format_.sizeimage;
        b.flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC |
                  (error_frames.count(k) ? V4L2_BUF_FLAG_ERROR : 0);
        b.field = V4L2_FIELD_NONE;
        b.sequence = sequence_of(k);
        const gint64 now = g_get_monotonic_time();
        dequeue_times_us.push_back(now);
        b.timestamp.tv_sec = now / G_USEC_PER_SEC;
        b.timestamp.tv_usec = now % G_USEC_PER_SEC;
        return 0;
    }

    // Every line ends in padding bytes no pixel has, so that a reader ignoring bytesperline shows.
    void fill_ramp(guint64 k, guint8* data) const
    {
        const guint32 bpp = bytes_per_pixel(format_.pixelformat);
        for (guint32 y = 0; y < format_.height; ++y) {
            guint8* line = data + (gsize)y * format_.bytesperline;
            for (guint32 x = 0; x < format_.width; ++x) {
                const guint32 v = ramp(k, x, y, format_.pixelformat);
                line[x * bpp] = (guint8)v;
                if (bpp == 2)
                    line[x * bpp + 1] = (guint8)(v >> 8);
            }
            memset(line + format_.width * bpp, 0xa5, format_.bytesperline - format_.width * bpp);
        }
    }

    int streamon(int type)
    {
        ++streamon_calls;
        if (gone_)
            return fail(ENODEV);
        if (type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buffers_.empty())
            return fail(EINVAL);
        streaming_ = true;
        return 0;
    }

    int streamoff(int type)
    {
        ++streamoff_calls;
        if (gone_)
            return fail(ENODEV);
        if (type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
            return fail(EINVAL);
        // STREAMOFF hands every queued buffer back to the application.
        streaming_ = false;
        queue_.clear();
        for (Buffer& b : buffers_)
            b.queued = false;
        return 0;
    }

    mutable std::mutex mutex_;
    std::condition_variable sleeping_cv_;
    int sleeping_polls_ = 0;
    std::set<int> fds_;
    mutable v4l2_pix_format format_ = {};
    v4l2_rect crop_ = {};
    std::vector<Buffer> buffers_;
    std::deque<guint32> queue_;
    bool streaming_ = false;
    bool gone_ = false;
    guint64 next_frame_ = 0;
};

#endif
