// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The V4L2 capture backend of cactisrc, over a thin seam of the system calls it makes, so that a
// test can put a fake device that speaks the ioctl protocol behind it. Internal to the plugin.

#ifndef GST_CACTI_V4L2_H
#define GST_CACTI_V4L2_H

#include <poll.h>
#include <sys/types.h>

#include <memory>

#include "gstcacticapture.h"

/* The system calls the V4L2 backend makes on the device, and nothing else. poll() is called with
   the device's fd together with the capture's own wakeup fd (an eventfd that unlock() signals), so
   an implementation that owns only the device's fd must hand the others to the real ::poll in the
   same wait (tests/fake_v4l2_device.hpp does). */
class CactiV4l2Io
{
public:
    virtual ~CactiV4l2Io() {}
    virtual int open(const char* path, int flags) = 0;
    virtual int close(int fd) = 0;
    //! Returns -1 with errno set on failure, as ioctl(2).
    virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
    virtual void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) = 0;
    virtual int munmap(void* addr, size_t length) = 0;
    virtual int poll(struct pollfd* fds, nfds_t nfds, int timeout_ms) = 0;
};

//! The real system calls (open(2), ioctl(2), mmap(2), poll(2), ...).
CactiV4l2Io* cacti_v4l2_system_io();

/* The key of an object-data pointer (a CactiV4l2Io*, owned by the caller) that makes cactisrc reach
   its V4L2 device through it instead of cacti_v4l2_system_io(). A test seam, not an API. */
#define CACTI_V4L2_IO_DATA_KEY "cacti-v4l2-io"

/* Opens settings.camera (a /dev/videoN path; empty is /dev/video0) through @p io, checks that it is
   a single-planar capture device with streaming I/O, crops to the region's offset when it has one
   (V4L2_SEL_TGT_CROP), sets the format (Mono8 GREY, Mono12 Y12, Mono16 Y16) with the region's size
   (an unset width or height keeps the device's, or the rest of the sensor from the offset; the
   driver's adjusted size is taken unless the region gave one), and the exposure (manual, in
   V4L2's 100 µs units, rounded, at least one) and gain controls when asked. Frames come out as
   packed rows whatever the driver's bytesperline; frame ids are V4L2 sequence numbers unwrapped to
   64 bits, counted afresh from each start() as the driver restarts them at VIDIOC_STREAMON.
   The trigger modes NONE and GPIO need nothing of the device; with SOFTWARE the capture opens,
   but software_trigger() fails with GST_CORE_ERROR_NOT_IMPLEMENTED.
   Returns NULL with @p error set on failure, in GST_RESOURCE_ERROR: NOT_FOUND (no such device),
   OPEN_READ_WRITE (cannot open it), BUSY (in use), SETTINGS (not a capture device, a format, size,
   crop or control it refuses); the message names the device. @p io must outlive the capture. */
std::unique_ptr<CactiCapture> cacti_capture_new_v4l2(const CactiCaptureSettings& settings, CactiV4l2Io* io,
                                                     GError** error);

#endif
