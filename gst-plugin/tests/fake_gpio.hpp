// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// FakeGpio: a CactiGpio whose lines record every set() instead of driving a pin, for tests of the
// trigger and of cactisrc (hand it to the element as object data under CACTI_GPIO_DATA_KEY).
//
// Every chip exists and has 64 lines unless told otherwise; what it is told to refuse, it refuses
// with the codes and messages of cacti_gpio_system(). The lines share the fake's records, so a line
// may outlive the fake (as it can in an element being torn down). Thread-safe: an element's
// streaming thread may pulse while the test thread reads the records.
//
//     FakeGpio gpio;
//     g_object_set_data(G_OBJECT(src), CACTI_GPIO_DATA_KEY, static_cast<CactiGpio*>(&gpio));
//     ... run the pipeline ...
//     for (const FakeGpioPulse& p : gpio.pulses(17)) CHECK(p.width_us >= 100);
//     CHECK(!gpio.is_open());   // the element released its line when it stopped

#ifndef GST_CACTI_FAKE_GPIO_HPP
#define GST_CACTI_FAKE_GPIO_HPP

#include <cerrno>
#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <gst/gst.h>

#include "gstcactitrigger.h"

//! One open_line() call as it was asked, whether it succeeded or not.
struct FakeGpioRequest
{
    std::string chip;
    guint line;
    gboolean active_low;
};

//! One set() that succeeded.
struct FakeGpioEdge
{
    std::string chip;
    guint line;
    gint64 time_us; //!< g_get_monotonic_time() inside set()
    gboolean active; //!< the logical level asked for
    gboolean high; //!< the electrical level it gave: inverted for an active-low line
};

//! A completed pulse: a set(TRUE) on an inactive line, then the next set(FALSE).
struct FakeGpioPulse
{
    std::string chip;
    guint line;
    gint64 start_us; //!< g_get_monotonic_time() of the edge into active
    gint64 width_us; //!< from that edge to the edge back into inactive
};

class FakeGpio : public CactiGpio
{
public:
    static constexpr guint kDefaultLineCount = 64;

    FakeGpio() : state_(std::make_shared<State>()) {}

    // ---- What the fake is told to refuse -------------------------------------------------------

    //! open_line() on @p chip fails with GST_RESOURCE_ERROR_NOT_FOUND, as for a chip that is not there.
    void remove_chip(const std::string& chip)
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->missing_chips.push_back(chip);
    }

    //! Every chip has @p count lines: open_line() of a higher one fails with GST_RESOURCE_ERROR_NOT_FOUND.
    void set_line_count(guint count)
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->line_count = count;
    }

    /* Line @p line of every chip is held by @p consumer: open_line() fails with
       GST_RESOURCE_ERROR_OPEN_WRITE naming it. (A line that a FakeGpioLine holds is busy anyway, as
       for the kernel, with consumer "cactisrc".) */
    void make_line_busy(guint line, const std::string& consumer = "other-program")
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->busy_lines[line] = consumer;
    }

    /* After @p successes more set() calls that succeed (on any line), every set() fails with
       GST_RESOURCE_ERROR_WRITE and leaves the level as it was: 0 fails the next one, 1 lets a pulse
       go active and fails its edge back. */
    void fail_set_after(guint successes)
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->set_failing = true;
        state_->successes_before_failure = successes;
    }

    //! set() succeeds again.
    void stop_failing_set()
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->set_failing = false;
    }

    // ---- What the fake saw ---------------------------------------------------------------------

    //! Every open_line() call, in order, failed ones included.
    std::vector<FakeGpioRequest> requests() const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        return state_->requests;
    }

    //! How many open_line() calls returned a line.
    guint open_count() const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        return state_->open_count;
    }

    //! How many lines are held now (returned and not yet destroyed).
    guint held_count() const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        guint held = 0;
        for (const auto& entry : state_->lines)
            held += entry.second.held ? 1 : 0;
        return held;
    }

    //! Whether any line is held now.
    bool is_open() const { return held_count() > 0; }

    //! Whether line @p line of some chip is held now.
    bool is_open(guint line) const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        for (const auto& entry : state_->lines)
            if (entry.first.second == line && entry.second.held)
                return true;
        return false;
    }

    //! How many set() calls were made, failed ones included.
    guint set_count() const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        return state_->set_count;
    }

    //! Every set() that succeeded, in the order of the calls.
    std::vector<FakeGpioEdge> edges() const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        return state_->edges;
    }

    //! The completed pulses of every line, by start time (a pulse still active is not one yet).
    std::vector<FakeGpioPulse> pulses() const
    {
        std::vector<FakeGpioPulse> all;
        {
            std::lock_guard<std::mutex> lock(state_->mutex);
            for (const auto& entry : state_->lines)
                append_pulses(entry.first, &all);
        }
        std::stable_sort(all.begin(), all.end(),
                         [](const FakeGpioPulse& a, const FakeGpioPulse& b) { return a.start_us < b.start_us; });
        return all;
    }

    //! The completed pulses of line @p line (of any chip), by start time.
    std::vector<FakeGpioPulse> pulses(guint line) const
    {
        std::vector<FakeGpioPulse> of_line;
        for (const FakeGpioPulse& p : pulses())
            if (p.line == line)
                of_line.push_back(p);
        return of_line;
    }

    /* The logical level that line @p line (of the first chip, by name, that opened it) was last set
       to, released or not; FALSE for a line never set. */
    gboolean level(guint line) const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        const LineState* s = find_line(line);
        return s ? s->active : FALSE;
    }

    //! The electrical level of line @p line: level() inverted for a line requested active-low.
    gboolean electrical_level(guint line) const
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        const LineState* s = find_line(line);
        return s ? (s->active != s->active_low) : FALSE;
    }

private:
    typedef std::pair<std::string, guint> LineKey;

    struct LineState
    {
        bool held = false;
        gboolean active_low = FALSE;
        gboolean active = FALSE;
    };

    struct State
    {
        mutable std::mutex mutex;
        std::vector<std::string> missing_chips;
        guint line_count = kDefaultLineCount;
        std::map<guint, std::string> busy_lines;
        bool set_failing = false;
        guint successes_before_failure = 0;
        std::vector<FakeGpioRequest> requests;
        guint open_count = 0;
        guint set_count = 0;
        std::map<LineKey, LineState> lines;
        std::vector<FakeGpioEdge> edges;
    };

    class Line : public CactiGpioLine
    {
    public:
        Line(std::shared_ptr<State> state, LineKey key) : state_(std::move(state)), key_(std::move(key)) {}

        ~Line() override
        {
            std::lock_guard<std::mutex> lock(state_->mutex);
            state_->lines[key_].held = false;
        }

        gboolean set(gboolean active, GError** error) override
        {
            std::lock_guard<std::mutex> lock(state_->mutex);
            ++state_->set_count;
            if (state_->set_failing) {
                if (state_->successes_before_failure == 0) {
                    g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_WRITE,
                                "Could not drive GPIO line %u of \"%s\" %s: %s", key_.second, key_.first.c_str(),
                                active ? "active" : "inactive", g_strerror(EIO));
                    return FALSE;
                }
                --state_->successes_before_failure;
            }
            LineState& line = state_->lines[key_];
            line.active = active ? TRUE : FALSE;
            state_->edges.push_back(FakeGpioEdge{key_.first, key_.second, g_get_monotonic_time(), line.active,
                                                 line.active != line.active_low});
            return TRUE;
        }

    private:
        std::shared_ptr<State> state_;
        const LineKey key_;
    };

public:
    std::unique_ptr<CactiGpioLine> open_line(const std::string& chip, guint line, gboolean active_low,
                                             GError** error) override
    {
        std::lock_guard<std::mutex> lock(state_->mutex);
        state_->requests.push_back(FakeGpioRequest{chip, line, active_low});
        const bool chip_missing =
            chip.empty() ||
            std::find(state_->missing_chips.begin(), state_->missing_chips.end(), chip) != state_->missing_chips.end();
        if (chip_missing) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                        "GPIO chip \"%s\" not found (line %u): %s", chip.c_str(), line, g_strerror(ENOENT));
            return nullptr;
        }
        if (line >= state_->line_count) {
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND,
                        "GPIO chip \"%s\" has no line %u (it has %u lines)", chip.c_str(), line, state_->line_count);
            return nullptr;
        }
        const LineKey key(chip, line);
        const auto busy = state_->busy_lines.find(line);
        const bool held_here = state_->lines.count(key) && state_->lines[key].held;
        if (busy != state_->busy_lines.end() || held_here) {
            const std::string consumer = held_here ? "cactisrc" : busy->second;
            g_set_error(error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_WRITE,
                        "GPIO line %u of \"%s\" is busy or cannot be requested: %s (held by \"%s\")", line,
                        chip.c_str(), g_strerror(EBUSY), consumer.c_str());
            return nullptr;
        }
        // Requested as an output at its inactive level, as libgpiod is asked to.
        LineState& state = state_->lines[key];
        state.held = true;
        state.active_low = active_low ? TRUE : FALSE;
        state.active = FALSE;
        ++state_->open_count;
        return std::unique_ptr<CactiGpioLine>(new Line(state_, key));
    }

private:
    //! Appends the completed pulses of line @p key to @p out; the mutex is held.
    void append_pulses(const LineKey& key, std::vector<FakeGpioPulse>* out) const
    {
        bool in_pulse = false;
        gint64 start_us = 0;
        for (const FakeGpioEdge& e : state_->edges) {
            if (e.chip != key.first || e.line != key.second)
                continue;
            if (e.active && !in_pulse) {
                in_pulse = true;
                start_us = e.time_us;
            } else if (!e.active && in_pulse) {
                in_pulse = false;
                out->push_back(FakeGpioPulse{key.first, key.second, start_us, e.time_us - start_us});
            }
        }
    }

    //! The line with offset @p line of the first chip by name; the mutex is held.
    const LineState* find_line(guint line) const
    {
        for (const auto& entry : state_->lines)
            if (entry.first.second == line)
                return &entry.second;
        return nullptr;
    }

    std::shared_ptr<State> state_;
};

#endif
