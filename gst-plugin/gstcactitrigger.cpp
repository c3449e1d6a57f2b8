// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The GPIO trigger: one pulse on a CactiGpioLine per pulse(). No libgpiod here (see
// gstcactigpio.cpp), so that the tests can run it against a fake line.

#include <time.h>

#include <cerrno>
#include <utility>

#include "gstcactitrigger.h"

namespace
{

// Sleeping is the right wait for most of a pulse, but a sleep ends late by the timer slack and
// the wake-up latency (typically 50-100 µs on a desktop kernel), which is as long as the shortest
// pulses. So the wait sleeps until this long before the deadline and spins the rest on the clock.
const gint64 kSpinNs = 200 * 1000;

gint64 monotonic_ns()
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (gint64)now.tv_sec * 1000000000 + now.tv_nsec;
}

//! Returns no earlier than @p deadline_ns on CLOCK_MONOTONIC (the clock of g_get_monotonic_time()).
void wait_until(gint64 deadline_ns)
{
    const gint64 wake_ns = deadline_ns - kSpinNs;
    if (wake_ns > monotonic_ns()) {
        struct timespec wake;
        wake.tv_sec = (time_t)(wake_ns / 1000000000);
        wake.tv_nsec = (long)(wake_ns % 1000000000);
        // An absolute deadline, so that a signal's EINTR resumes instead of restarting the wait.
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, NULL) == EINTR) {
        }
    }
    // The clock, not the sleep, decides when the wait is over: never shorter than asked.
    while (monotonic_ns() < deadline_ns) {
    }
}

class GpioTrigger : public CactiTrigger
{
public:
    GpioTrigger(std::unique_ptr<CactiGpioLine> line, guint pulse_width_us)
        : line_(std::move(line)), pulse_width_ns_((gint64)pulse_width_us * 1000)
    {
    }

    gboolean pulse(GError** error) override
    {
        if (!line_->set(TRUE, error))
            return FALSE;
        // Timed from the return of set(), when the edge is already out: whoever timestamps the
        // edge (the kernel, a scope, the fake) sees it no later than this, so no pulse is short.
        wait_until(monotonic_ns() + pulse_width_ns_);
        if (!line_->set(FALSE, error)) {
            // The edge that triggered went out, but the line may be stuck active; the next pulse
            // would then have no edge, so this is an error of this pulse, not of the next.
            g_prefix_error(error, "Trigger pulse could not end, the line may be left active: ");
            return FALSE;
        }
        return TRUE;
    }

private:
    std::unique_ptr<CactiGpioLine> line_;
    const gint64 pulse_width_ns_;
};

} // namespace

std::unique_ptr<CactiTrigger> cacti_gpio_trigger_new(std::unique_ptr<CactiGpioLine> line, guint pulse_width_us)
{
    g_return_val_if_fail(line != nullptr, nullptr);
    // A width of 0 would leave the pulse as long as two set() calls happen to take, which nobody
    // can rely on; 1 µs is the shortest width that is still a promise.
    return std::unique_ptr<CactiTrigger>(new GpioTrigger(std::move(line), MAX(pulse_width_us, 1u)));
}
