// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The camera behind cactisrc: one small interface that the Aravis and V4L2 backends implement.
// Internal to the plugin; not an installed API.

#ifndef GST_CACTI_CAPTURE_H
#define GST_CACTI_CAPTURE_H

#include <string>

#include <gst/gst.h>
#include <gst/video/video.h>

//! How the camera is told to expose. The stage follows the same trigger (see doc/camera.md).
enum CactiTriggerMode {
    CACTI_TRIGGER_NONE,      //!< free-running: the camera exposes on its own
    CACTI_TRIGGER_SOFTWARE,  //!< the camera exposes on a software command (GenICam TriggerSoftware)
    CACTI_TRIGGER_GPIO       //!< the camera exposes on an edge at its trigger input, driven by a GPIO line
};

//! The sensor's pixel format, as the GenICam PixelFormat names it.
enum CactiPixelFormat {
    CACTI_PIXEL_MONO8,   //!< GRAY8, 8 significant bits
    CACTI_PIXEL_MONO12,  //!< GRAY16_LE, 12 significant bits in the low bits
    CACTI_PIXEL_MONO16   //!< GRAY16_LE, 16 significant bits
};

//! What cactisrc asks of the camera; the backend applies what it can and reports what it cannot.
struct CactiCaptureSettings
{
    std::string camera;  //!< Aravis camera id (NULL-like "" is the first camera), or a V4L2 device path
    double exposure_us = 0;  //!< exposure time in µs; <= 0 keeps the camera's
    double gain = -1;        //!< gain in the camera's units (dB for GenICam); < 0 keeps the camera's
    CactiPixelFormat format = CACTI_PIXEL_MONO8;
    // Region of interest; a width or height of 0 is the whole sensor from the offset.
    gint roi_x = 0, roi_y = 0, roi_width = 0, roi_height = 0;
    CactiTriggerMode trigger = CACTI_TRIGGER_NONE;
    std::string trigger_source = "Line0";  //!< GenICam TriggerSource used with CACTI_TRIGGER_GPIO
    guint timeout_ms = 1000;               //!< how long grab() waits for one frame
};

//! One frame from the camera.
struct CactiFrame
{
    GstBuffer* buffer = NULL;  //!< owned by the caller: the pixels, copied out of the driver's memory
    guint64 frame_id = 0;      //!< the camera's frame count, unwrapped to 64 bits (GigE block id, V4L2 sequence)
    //! When the camera stamped the frame, in ns of its own clock (GigE Vision timestamp, V4L2 buffer
    //! timestamp); GST_CLOCK_TIME_NONE when it gives none. Only differences between frames mean anything.
    GstClockTime device_time = GST_CLOCK_TIME_NONE;
};

enum CactiGrabResult {
    CACTI_GRAB_OK,        //!< a complete frame is in the CactiFrame
    CACTI_GRAB_LOST,      //!< a frame arrived incomplete (frame_id is set, no buffer): it is dropped
    CACTI_GRAB_TIMEOUT,   //!< no frame within timeout_ms; the error says so
    CACTI_GRAB_FLUSHING,  //!< unlock() interrupted the wait
    CACTI_GRAB_ERROR      //!< the camera failed or vanished; the error says why
};

/* A camera as cactisrc uses it. Created open and configured by a backend's factory; then
   start() .. grab()* .. stop(). unlock() and unlock_stop() may be called from any thread. Every
   failure is a GError in the GST_RESOURCE_ERROR domain (or GST_CORE_ERROR_NOT_IMPLEMENTED) whose
   message names the camera and what was wrong, ready for GST_ELEMENT_ERROR. */
class CactiCapture
{
public:
    virtual ~CactiCapture() {}

    //! The frames' size and format once configured.
    virtual gint width() const = 0;
    virtual gint height() const = 0;
    virtual GstVideoFormat format() const = 0;
    //! Significant bits per pixel: 8, 12 or 16.
    virtual gint bit_depth() const = 0;
    //! The exposure in µs as the camera has it after configuration (its own when none was asked).
    virtual double exposure_us() const = 0;

    virtual gboolean start(GError** error) = 0;
    virtual void stop() = 0;
    //! Makes the camera expose once (TriggerSoftware). Backends without it fail with NOT_IMPLEMENTED.
    virtual gboolean software_trigger(GError** error) = 0;
    //! Waits up to the settings' timeout for the next frame.
    virtual CactiGrabResult grab(CactiFrame& frame, GError** error) = 0;
    //! Makes a wait in grab() return CACTI_GRAB_FLUSHING now, and every grab() until unlock_stop().
    virtual void unlock() = 0;
    virtual void unlock_stop() = 0;
};

#endif
