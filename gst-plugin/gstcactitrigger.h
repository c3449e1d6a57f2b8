// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The trigger that starts one stage sweep and one camera exposure together, behind one small
// interface: open (a factory), pulse, close (the destructor). Internal to the plugin.

#ifndef GST_CACTI_TRIGGER_H
#define GST_CACTI_TRIGGER_H

#include <memory>
#include <string>

#include <gst/gst.h>

class CactiTrigger
{
public:
    //! Releases what open took (a GPIO line).
    virtual ~CactiTrigger() {}
    //! Fires once. FALSE with @p error set (GST_RESOURCE_ERROR, naming the resource) when it cannot.
    virtual gboolean pulse(GError** error) = 0;
};

//! One GPIO output line, requested and held until destroyed. The only seam over libgpiod.
class CactiGpioLine
{
public:
    //! Releases the line and closes the chip it was requested from; its level is then the chip's.
    virtual ~CactiGpioLine() {}
    /* Drives the line to its logical level @p active (the chip inverts it for an active-low line).
       FALSE with @p error set (GST_RESOURCE_ERROR_WRITE, naming the chip and the line) when it
       cannot. */
    virtual gboolean set(gboolean active, GError** error) = 0;
};

//! What opens GPIO lines: libgpiod on a real machine (cacti_gpio_system()), a fake in the tests.
class CactiGpio
{
public:
    virtual ~CactiGpio() {}
    /* Opens @p chip (a name such as gpiochip0, a path such as /dev/gpiochip0, a number, or the
       chip's label) and requests @p line as an output, inactive, with consumer "cactisrc". On
       failure returns NULL and sets @p error: GST_RESOURCE_ERROR_NOT_FOUND for a missing chip or
       line, GST_RESOURCE_ERROR_OPEN_WRITE for a line that is busy or cannot be requested; the
       message names the chip and the line. */
    virtual std::unique_ptr<CactiGpioLine> open_line(const std::string& chip, guint line, gboolean active_low,
                                                     GError** error) = 0;
};

//! The libgpiod implementation (gstcactigpio.cpp, the only file that calls libgpiod).
CactiGpio* cacti_gpio_system();

/* The key of an object-data pointer (a CactiGpio*, owned by the caller) that makes cactisrc open its
   GPIO lines through it instead of cacti_gpio_system(). A test seam, not an API. */
#define CACTI_GPIO_DATA_KEY "cacti-gpio"

/* A trigger that pulses @p line: active for @p pulse_width_us µs, then inactive. Takes the line and
   releases it when destroyed. The edge into the active level is the trigger; pulse() blocks until
   the pulse has ended and leaves the line inactive. The width is never shorter than asked (timed
   on CLOCK_MONOTONIC from the return of set(active)); it is longer by the time set(inactive)
   takes, and by scheduling delays on a loaded machine. A @p pulse_width_us of 0 is taken as 1.
   pulse() fails with the line's error, unchanged when the line did not go active, and prefixed
   with a note that the line may be left active when only the edge back failed. NULL @p line
   gives NULL. */
std::unique_ptr<CactiTrigger> cacti_gpio_trigger_new(std::unique_ptr<CactiGpioLine> line, guint pulse_width_us);

#endif
