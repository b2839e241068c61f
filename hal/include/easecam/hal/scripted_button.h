// The simulation's button: a timeline file and, optionally, a control FIFO.
//
// Script: one event a line, `<when> press|release`; `<when>` is seconds from the first frame
// (`1.50`, also written `1.50s` or `at 1.50 s`) or a frame number (`f45`, the time frame 45 of
// the recording is stamped with); `#` starts a comment; blank lines are fine. An event at a
// frame's time is handled before that frame.
//
// FIFO: lines `press`, `release`, `click` (press + release 100 ms later) and `hold SECONDS`,
// taking effect when read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "easecam/common/fd.h"
#include "easecam/hal/button.h"

namespace easecam::hal {

struct ScriptEvent {
    bool at_frame = false;   // `f45` rather than seconds
    int64_t frame = 0;
    int64_t offset_ns = 0;   // seconds form, from the first frame
    bool pressed = false;
    int line = 0;
};

// The largest script file read (about 40,000 events): a script is written by hand or a test.
inline constexpr std::size_t kMaxButtonScriptBytes = std::size_t{1} << 20;

// Parses a script; errors are "NAME:LINE: reason".
Expected<std::vector<ScriptEvent>> parse_button_script(std::string_view text, const std::string& name);

class ScriptedButton final : public Button {
public:
    // `events` may be empty (FIFO only). Nothing is due until set_time_base().
    explicit ScriptedButton(std::vector<ScriptEvent> events, std::string name = "script");
    // A script file: a regular file of at most kMaxButtonScriptBytes (a FIFO or /dev/zero is
    // refused; the control FIFO is open_fifo's).
    static Expected<ScriptedButton> load(const std::string& path);

    // Opens (creating if needed) a control FIFO.
    Status open_fifo(const std::string& path);
    // Places the script on the timeline: the first frame's timestamp and the frame period.
    void set_time_base(int64_t first_frame_ns, int64_t frame_period_ns);
    bool has_time_base() const { return based_; }

    std::string describe() const override { return "scripted:" + name_; }
    int wait_fd() const override { return fifo_.get(); }
    int64_t next_due_ns() const override;
    Expected<std::size_t> read_edges(int64_t now_ns, std::span<ButtonEdge> out) override;
    // Every script event has been delivered (the FIFO never counts as unfinished).
    bool script_done() const { return next_ >= timeline_.size() && based_; }

    bool on_timeline() const override { return true; }
    void on_frame(int64_t timestamp_ns, int64_t frame_period_ns) override {
        if (!based_) set_time_base(timestamp_ns, frame_period_ns);
    }
    bool schedule_done() const override { return script_done() || !based_; }
    std::size_t script_size() const { return events_.size(); }

private:
    std::string name_;
    std::vector<ScriptEvent> events_;
    std::vector<ButtonEdge> timeline_;  // resolved, sorted by time
    std::size_t next_ = 0;
    bool based_ = false;
    UniqueFd fifo_;
    UniqueFd fifo_keepalive_;  // our own writer, so the FIFO never reports end-of-file
    std::vector<ButtonEdge> fifo_pending_;
    char line_[128] = {};
    std::size_t line_len_ = 0;
    std::string fifo_path_;
};

}  // namespace easecam::hal
