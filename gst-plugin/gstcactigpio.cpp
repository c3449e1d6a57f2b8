// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// cacti_gpio_system(): GPIO output lines through libgpiod 1.x (the character device
// /dev/gpiochipN), behind the CactiGpio / CactiGpioLine seam of gstcactitrigger.h.
//
// This is the only file of the project that calls libgpiod. libgpiod 2.x replaced the 1.x API
// (chips, lines and per-line requests became gpiod_chip / gpiod_line_settings /
// gpiod_line_config / gpiod_request_config / gpiod_line_request, and gpiod_chip_open_lookup is
// gone), so porting to 2.x means rewriting this file and the libgpiod<2 check in
// gst-plugin/CMakeLists.txt; nothing else depends on the version.

#include <cerrno>
#include <string>

#include <gpiod.h>

#include "gstcactitrigger.h"

namespace
{

const char* const kConsumer = "cactisrc";

//! A requested output line and the chip handle it came from; gives both back when destroyed.
class GpiodLine : public CactiGpioLine
{
public:
    GpiodLine(gpiod_chip* chip, gpiod_line* line, const std::string& chip_name, guint offset)
        : chip_(chip), line_(line), chip_name_(chip_name), offset_(offset)
    {
    }

    ~GpiodLine() override
    {
        // Closing the chip would release the line as well; releasing it first says what we mean
        // and does not depend on that detail of 1.x.
        gpiod_line_release(line_);
        gpiod_chip_close(chip_);
    }

    GpiodLine(const GpiodLine&) = delete;
    GpiodLine& operator=(const GpiodLine&) = delete;

    gboolean set(gboolean active, GError** error) override
    {
        // The line was requested active-low when asked to be, so the kernel inverts: 1 is always
        // the logical active level here.
        if (gpiod_line_set_value(line_, active ? 1 : 0) == 0)
            return TRUE;
        const int saved_errno = errno;
        g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_WRITE,
                    "Could not drive GPIO line %u of \"%s\" %s: %s", offset_, chip_name_.c_str(),
                    active ? "active" : "inactive", g_strerror(saved_errno));
        return FALSE;
    }

private:
    gpiod_chip* chip_;
    gpiod_line* line_;
    const std::string chip_name_;
    const guint offset_;
};

class GpiodSystem : public CactiGpio
{
public:
    std::unique_ptr<CactiGpioLine> open_line(const std::string& chip_name, guint offset, gboolean active_low,
                                             GError** error) override
    {
        // An empty description would make libgpiod open "/dev/" itself; say what is wrong instead.
        if (chip_name.empty()) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                        "No GPIO chip given for GPIO line %u", offset);
            return nullptr;
        }
        errno = 0;
        gpiod_chip* chip = gpiod_chip_open_lookup(chip_name.c_str());
        if (!chip) {
            const int saved_errno = errno ? errno : ENOENT;
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                        "GPIO chip \"%s\" not found (line %u): %s", chip_name.c_str(), offset,
                        g_strerror(saved_errno));
            return nullptr;
        }
        // From here on every failure closes the chip before it returns.
        const guint num_lines = gpiod_chip_num_lines(chip);
        gpiod_line* line = offset < num_lines ? gpiod_chip_get_line(chip, offset) : nullptr;
        if (!line) {
            const int saved_errno = errno;
            if (offset >= num_lines)
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                            "GPIO chip \"%s\" has no line %u (it has %u lines)", chip_name.c_str(), offset,
                            num_lines);
            else
                g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                            "GPIO chip \"%s\" has no line %u (it has %u lines): %s", chip_name.c_str(), offset,
                            num_lines, g_strerror(saved_errno));
            gpiod_chip_close(chip);
            return nullptr;
        }
        const int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
        if (gpiod_line_request_output_flags(line, kConsumer, flags, 0) != 0) {
            const int saved_errno = errno;
            // The consumer libgpiod read when it looked the line up is the one that holds it now,
            // the most useful thing to tell whoever has to free the line.
            const char* holder = gpiod_line_update(line) == 0 ? gpiod_line_consumer(line) : nullptr;
            const std::string held_by = holder && *holder ? std::string(" (held by \"") + holder + "\")" : "";
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_WRITE,
                        "GPIO line %u of \"%s\" is busy or cannot be requested: %s%s", offset, chip_name.c_str(),
                        g_strerror(saved_errno), held_by.c_str());
            gpiod_chip_close(chip);
            return nullptr;
        }
        return std::unique_ptr<CactiGpioLine>(new GpiodLine(chip, line, chip_name, offset));
    }
};

} // namespace

CactiGpio* cacti_gpio_system()
{
    // Stateless, so one shared instance serves every element; never destroyed, so that it
    // outlives any element that might still hold a pointer to it at exit.
    static GpiodSystem* const system = new GpiodSystem();
    return system;
}
