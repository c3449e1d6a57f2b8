// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Tests of the GPIO trigger against FakeGpio, and of libgpiod's open of a chip that is not there:
// test_gst_trigger CASE (see main()). Timing checks are lower bounds only, so that a slow or loaded
// machine cannot fail them.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <glib.h>
#include <gst/gst.h>

#include "fake_gpio.hpp"
#include "gst_test_utils.hpp"
#include "gstcactitrigger.h"

/* The first N from @p from up with no /dev/gpiochipN: on a machine without GPIO (as the build
   machines are) @p from itself, and a machine with chips cannot make the test open a real one. */
static guint absent_chip_number(guint from)
{
    for (guint n = from;; ++n) {
        gchar* path = g_strdup_printf("/dev/gpiochip%u", n);
        const bool exists = g_file_test(path, G_FILE_TEST_EXISTS);
        g_free(path);
        if (!exists)
            return n;
    }
}

//! Opens line 17 of gpiochip0 of @p gpio, active-high; NULL (and a message) when it cannot.
static std::unique_ptr<CactiGpioLine> open_line_17(CactiGpio* gpio, gboolean active_low = FALSE)
{
    GError* err = NULL;
    std::unique_ptr<CactiGpioLine> line = gpio->open_line("gpiochip0", 17, active_low, &err);
    if (!line) {
        std::fprintf(stderr, "open_line: %s\n", err ? err->message : "(no error)");
        g_clear_error(&err);
    }
    return line;
}

/* libgpiod's real open fails with NOT_FOUND, naming the chip and the line, for a chip that is not
   there, asked for by name, by path or by number. */
static int missing_chip()
{
    const std::string by_name = "gpiochip" + std::to_string(absent_chip_number(0));
    const std::string by_path = "/dev/gpiochip" + std::to_string(absent_chip_number(7));
    const std::string by_number = std::to_string(absent_chip_number(3));
    for (const std::string& chip : {by_name, by_path, by_number}) {
        GError* err = NULL;
        std::unique_ptr<CactiGpioLine> line = cacti_gpio_system()->open_line(chip, 17, FALSE, &err);
        CHECK(!line);
        CHECK(resource_error_is(err, GST_RESOURCE_ERROR_NOT_FOUND, {"\"" + chip + "\"", "line 17"}));
        g_clear_error(&err);
        // Active-low takes the same path to the chip and fails the same way.
        line = cacti_gpio_system()->open_line(chip, 3, TRUE, &err);
        CHECK(!line);
        CHECK(resource_error_is(err, GST_RESOURCE_ERROR_NOT_FOUND, {"\"" + chip + "\"", "line 3"}));
        g_clear_error(&err);
        // A caller that does not want the error still gets NULL, and nothing crashes.
        CHECK(!cacti_gpio_system()->open_line(chip, 17, FALSE, NULL));
    }
    GError* err = NULL;
    CHECK(!cacti_gpio_system()->open_line("", 17, FALSE, &err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_NOT_FOUND, {"line 17"}));
    g_clear_error(&err);
    return 0;
}

/* N pulses of width W give N pulses of width >= W, one after the other, each going active then
   back to inactive, on the line asked for, for widths from a spin-only one to a sleeping one. */
static int pulses()
{
    const guint count = 5;
    for (guint width_us : {20u, 150u, 500u, 3000u}) {
        FakeGpio gpio;
        std::unique_ptr<CactiTrigger> trigger = cacti_gpio_trigger_new(open_line_17(&gpio), width_us);
        CHECK(trigger);
        CHECK(gpio.requests().size() == 1);
        CHECK(gpio.requests()[0].chip == "gpiochip0");
        CHECK(gpio.requests()[0].line == 17);
        CHECK(!gpio.requests()[0].active_low);
        CHECK(gpio.edges().empty());
        for (guint i = 0; i < count; ++i) {
            GError* err = NULL;
            CHECK(trigger->pulse(&err));
            CHECK(err == NULL);
            // pulse() returns only once the pulse is over.
            CHECK(!gpio.level(17));
            CHECK(!gpio.electrical_level(17));
            CHECK(gpio.pulses(17).size() == i + 1);
        }
        // The edges themselves: active, inactive, ..., each pair at least W apart.
        const std::vector<FakeGpioEdge> edges = gpio.edges();
        CHECK(edges.size() == 2 * count);
        for (guint i = 0; i < edges.size(); ++i) {
            CHECK(edges[i].chip == "gpiochip0" && edges[i].line == 17);
            CHECK(edges[i].active == (i % 2 == 0 ? TRUE : FALSE));
            CHECK(edges[i].high == edges[i].active);
            if (i > 0)
                CHECK(edges[i].time_us >= edges[i - 1].time_us);
        }
        for (guint i = 0; i < count; ++i)
            CHECK(edges[2 * i + 1].time_us - edges[2 * i].time_us >= (gint64)width_us);
        // And the fake's reading of them, which the element tests rely on.
        const std::vector<FakeGpioPulse> seen = gpio.pulses();
        CHECK(seen.size() == count);
        for (guint i = 0; i < count; ++i) {
            std::printf("width %u us: pulse %u at %" G_GINT64_FORMAT " us, %" G_GINT64_FORMAT " us wide\n", width_us,
                        i, seen[i].start_us - seen[0].start_us, seen[i].width_us);
            CHECK(seen[i].line == 17);
            CHECK(seen[i].width_us >= (gint64)width_us);
            CHECK(seen[i].width_us < G_USEC_PER_SEC);
            CHECK(seen[i].start_us == edges[2 * i].time_us);
            if (i > 0)
                CHECK(seen[i].start_us >= seen[i - 1].start_us + seen[i - 1].width_us);
        }
        CHECK(gpio.set_count() == 2 * count);
    }
    return 0;
}

/* An active-low line is requested active-low, and the trigger still drives logical levels: the
   pin goes low for the pulse and rests high. */
static int active_low()
{
    FakeGpio gpio;
    std::unique_ptr<CactiTrigger> trigger = cacti_gpio_trigger_new(open_line_17(&gpio, TRUE), 100);
    CHECK(trigger);
    CHECK(gpio.requests().size() == 1);
    CHECK(gpio.requests()[0].active_low);
    // Requested at the inactive level: high.
    CHECK(!gpio.level(17));
    CHECK(gpio.electrical_level(17));
    for (int i = 0; i < 3; ++i) {
        GError* err = NULL;
        CHECK(trigger->pulse(&err));
        CHECK(err == NULL);
    }
    const std::vector<FakeGpioEdge> edges = gpio.edges();
    CHECK(edges.size() == 6);
    for (guint i = 0; i < edges.size(); ++i) {
        CHECK(edges[i].active == (i % 2 == 0 ? TRUE : FALSE));
        CHECK(edges[i].high == !edges[i].active);
    }
    CHECK(gpio.pulses(17).size() == 3);
    for (const FakeGpioPulse& p : gpio.pulses(17))
        CHECK(p.width_us >= 100);
    CHECK(!gpio.level(17));
    CHECK(gpio.electrical_level(17));
    return 0;
}

/* A line someone else holds, or one this process holds already, is refused with OPEN_WRITE naming
   the line, the chip and the holder; the refusal takes nothing, and the line opens once free. */
static int busy_line()
{
    FakeGpio gpio;
    gpio.make_line_busy(5, "stage-controller");
    GError* err = NULL;
    CHECK(!gpio.open_line("gpiochip0", 5, FALSE, &err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_OPEN_WRITE, {"line 5", "\"gpiochip0\"", "stage-controller"}));
    g_clear_error(&err);
    CHECK(gpio.open_count() == 0);
    CHECK(!gpio.is_open());

    std::unique_ptr<CactiTrigger> first = cacti_gpio_trigger_new(open_line_17(&gpio), 10);
    CHECK(first);
    CHECK(!gpio.open_line("gpiochip0", 17, FALSE, &err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_OPEN_WRITE, {"line 17", "\"gpiochip0\"", "cactisrc"}));
    g_clear_error(&err);
    CHECK(gpio.open_count() == 1);
    CHECK(gpio.held_count() == 1);
    // The failed second request did not disturb the first holder.
    CHECK(first->pulse(&err));
    CHECK(err == NULL);
    CHECK(gpio.pulses(17).size() == 1);
    first.reset();
    std::unique_ptr<CactiGpioLine> second = open_line_17(&gpio);
    CHECK(second);
    CHECK(gpio.open_count() == 2);
    return 0;
}

//! A line past the chip's last, and a chip that is not there, are NOT_FOUND naming both.
static int missing_line()
{
    FakeGpio gpio;
    gpio.set_line_count(32);
    gpio.remove_chip("gpiochip3");
    GError* err = NULL;
    CHECK(!gpio.open_line("gpiochip0", 99, FALSE, &err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_NOT_FOUND, {"\"gpiochip0\"", "line 99", "32 lines"}));
    g_clear_error(&err);
    CHECK(!gpio.open_line("gpiochip0", 32, FALSE, &err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_NOT_FOUND, {"line 32"}));
    g_clear_error(&err);
    CHECK(!gpio.open_line("gpiochip3", 4, TRUE, &err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_NOT_FOUND, {"\"gpiochip3\"", "line 4"}));
    g_clear_error(&err);
    CHECK(gpio.requests().size() == 3);
    CHECK(gpio.open_count() == 0);
    // The last line there is opens: the refusals were about the line, not the fake.
    std::unique_ptr<CactiGpioLine> last = gpio.open_line("gpiochip0", 31, FALSE, &err);
    CHECK(last);
    CHECK(err == NULL);
    CHECK(gpio.is_open(31));
    return 0;
}

/* A set() that fails makes pulse() fail with that error (WRITE, naming the line): on the way into
   active with nothing sent, and on the way back with a note that the line may be stuck active. A
   later pulse works again once the line does. */
static int set_failure()
{
    FakeGpio gpio;
    std::unique_ptr<CactiTrigger> trigger = cacti_gpio_trigger_new(open_line_17(&gpio), 50);
    CHECK(trigger);

    gpio.fail_set_after(0);
    GError* err = NULL;
    CHECK(!trigger->pulse(&err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_WRITE, {"line 17", "\"gpiochip0\"", "active"}));
    g_clear_error(&err);
    // The edge into active failed, so the trigger did not try the edge back.
    CHECK(gpio.set_count() == 1);
    CHECK(gpio.edges().empty());
    CHECK(!trigger->pulse(NULL));

    gpio.stop_failing_set();
    gpio.fail_set_after(1);
    CHECK(!trigger->pulse(&err));
    CHECK(resource_error_is(err, GST_RESOURCE_ERROR_WRITE, {"line 17", "\"gpiochip0\"", "inactive", "left active"}));
    g_clear_error(&err);
    CHECK(gpio.edges().size() == 1);
    CHECK(gpio.edges()[0].active);
    CHECK(gpio.level(17));
    CHECK(gpio.pulses().empty());

    gpio.stop_failing_set();
    CHECK(trigger->pulse(&err));
    CHECK(err == NULL);
    CHECK(!gpio.level(17));
    // The line was still active from the failed pulse, so the fake counts one pulse from there.
    CHECK(gpio.pulses(17).size() == 1);
    return 0;
}

/* Destroying the trigger releases its line, pulsed or not; a line may outlive the FakeGpio that
   made it (an element torn down after its test's fake). */
static int release()
{
    FakeGpio gpio;
    std::unique_ptr<CactiTrigger> trigger = cacti_gpio_trigger_new(open_line_17(&gpio), 10);
    CHECK(trigger);
    CHECK(gpio.is_open(17));
    CHECK(gpio.held_count() == 1);
    GError* err = NULL;
    CHECK(trigger->pulse(&err));
    CHECK(gpio.is_open(17));
    trigger.reset();
    CHECK(!gpio.is_open(17));
    CHECK(!gpio.is_open());
    CHECK(gpio.held_count() == 0);
    CHECK(!gpio.level(17));

    trigger = cacti_gpio_trigger_new(open_line_17(&gpio), 10);
    CHECK(trigger);
    CHECK(gpio.open_count() == 2);
    CHECK(gpio.is_open(17));
    trigger.reset();
    CHECK(!gpio.is_open());

    std::unique_ptr<FakeGpio> short_lived(new FakeGpio());
    trigger = cacti_gpio_trigger_new(open_line_17(short_lived.get()), 10);
    CHECK(trigger);
    short_lived.reset();
    CHECK(trigger->pulse(&err));
    trigger.reset();
    return 0;
}

/* A width of 0 is taken as 1 µs (the factory clamps it): the pulse is a real one, active then
   inactive, at least 1 µs wide. */
static int width_zero()
{
    FakeGpio gpio;
    std::unique_ptr<CactiTrigger> trigger = cacti_gpio_trigger_new(open_line_17(&gpio), 0);
    CHECK(trigger);
    for (int i = 0; i < 10; ++i) {
        GError* err = NULL;
        CHECK(trigger->pulse(&err));
        CHECK(err == NULL);
    }
    const std::vector<FakeGpioEdge> edges = gpio.edges();
    CHECK(edges.size() == 20);
    for (guint i = 0; i < edges.size(); i += 2) {
        CHECK(edges[i].active && !edges[i + 1].active);
        CHECK(edges[i + 1].time_us - edges[i].time_us >= 1);
    }
    CHECK(gpio.pulses(17).size() == 10);
    for (const FakeGpioPulse& p : gpio.pulses(17))
        CHECK(p.width_us >= 1);
    return 0;
}

int main(int argc, char** argv)
{
    return run_case(argc, argv,
                    {{"missing-chip", missing_chip},
                     {"pulses", pulses},
                     {"active-low", active_low},
                     {"busy-line", busy_line},
                     {"missing-line", missing_line},
                     {"set-failure", set_failure},
                     {"release", release},
                     {"width-zero", width_zero}});
}
