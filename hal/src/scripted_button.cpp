#include "easecam/hal/scripted_button.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace easecam::hal {

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

std::vector<std::string_view> words(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
        const std::size_t b = i;
        while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
        if (i > b) out.push_back(s.substr(b, i - b));
    }
    return out;
}

// "1.50" -> 1'500'000'000 exactly (up to 9 decimals, at most 10^6 seconds).
bool parse_seconds(std::string_view s, int64_t& ns) {
    if (s.empty()) return false;
    int64_t whole = 0, frac = 0;
    int frac_digits = 0;
    bool dot = false, any = false;
    for (char c : s) {
        if (c == '.' && !dot) {
            dot = true;
            continue;
        }
        if (c < '0' || c > '9') return false;
        any = true;
        if (!dot) {
            whole = whole * 10 + (c - '0');
            if (whole > 1000000) return false;
        } else {
            if (frac_digits == 9) return false;
            frac = frac * 10 + (c - '0');
            ++frac_digits;
        }
    }
    if (!any) return false;
    for (int d = frac_digits; d < 9; ++d) frac *= 10;
    ns = whole * kNsPerSecond + frac;
    return true;
}

bool parse_count(std::string_view s, int64_t& out) {
    if (s.empty() || s.size() > 9) return false;
    int64_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + (c - '0');
    }
    out = v;
    return true;
}

}  // namespace

Expected<std::vector<ScriptEvent>> parse_button_script(std::string_view text, const std::string& name) {
    std::vector<ScriptEvent> events;
    int line_no = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        const std::size_t nl = text.find('\n', pos);
        std::string_view line = text.substr(pos, nl == std::string_view::npos ? text.size() - pos : nl - pos);
        pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
        ++line_no;
        if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
        line = trim(line);
        if (line.empty()) continue;
        const auto bad = [&](const std::string& why) {
            return make_error(name + ":" + std::to_string(line_no) + ": " + why);
        };
        auto w = words(line);
        if (!w.empty() && w.front() == "at") w.erase(w.begin());
        // "1.50 s press" and "1.50s press" are the seconds form too.
        if (w.size() == 3 && w[1] == "s") w.erase(w.begin() + 1);
        if (w.size() != 2) return bad("expected '<when> press|release', got '" + std::string(line) + "'");
        ScriptEvent ev;
        ev.line = line_no;
        std::string_view when = w[0];
        if (when.front() == 'f') {
            ev.at_frame = true;
            if (!parse_count(when.substr(1), ev.frame))
                return bad("bad frame number '" + std::string(when) + "' (want f0, f45, ...)");
        } else {
            if (when.back() == 's') when.remove_suffix(1);
            if (!parse_seconds(when, ev.offset_ns))
                return bad("bad time '" + std::string(w[0]) + "' (want seconds like 1.50, or a frame like f45)");
        }
        if (w[1] == "press") ev.pressed = true;
        else if (w[1] == "release") ev.pressed = false;
        else return bad("unknown action '" + std::string(w[1]) + "' (want press or release)");
        events.push_back(ev);
    }
    return events;
}

ScriptedButton::ScriptedButton(std::vector<ScriptEvent> events, std::string name)
    : name_(std::move(name)), events_(std::move(events)) {
    fifo_pending_.reserve(16);
}

Expected<ScriptedButton> ScriptedButton::load(const std::string& path) {
    auto text = read_regular_file(path, kMaxButtonScriptBytes);
    if (!text) return make_error("button script: " + text.error().message);
    auto events = parse_button_script(text.value(), path);
    if (!events) return events.error();
    return ScriptedButton(std::move(events.value()), path);
}

Status ScriptedButton::open_fifo(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        if (::mkfifo(path.c_str(), 0600) != 0) return errno_error("cannot create FIFO", path);
    } else if (!S_ISFIFO(st.st_mode)) {
        return make_error("'" + path + "' exists and is not a FIFO");
    }
    fifo_.reset(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
    if (!fifo_) return errno_error("cannot open FIFO", path);
    fifo_keepalive_.reset(::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC));
    if (!fifo_keepalive_) return errno_error("cannot open FIFO", path);
    fifo_path_ = path;
    return {};
}

void ScriptedButton::set_time_base(int64_t first_frame_ns, int64_t frame_period_ns) {
    timeline_.clear();
    for (const ScriptEvent& e : events_)
        timeline_.push_back({e.pressed, first_frame_ns + (e.at_frame ? e.frame * frame_period_ns : e.offset_ns)});
    // Stable: events at the same time keep the script's order.
    std::stable_sort(timeline_.begin(), timeline_.end(),
                     [](const ButtonEdge& a, const ButtonEdge& b) { return a.timestamp_ns < b.timestamp_ns; });
    next_ = 0;
    based_ = true;
}

int64_t ScriptedButton::next_due_ns() const {
    int64_t due = kNever;
    if (based_ && next_ < timeline_.size()) due = timeline_[next_].timestamp_ns;
    for (const ButtonEdge& e : fifo_pending_) due = std::min(due, e.timestamp_ns);
    return due;
}

Expected<std::size_t> ScriptedButton::read_edges(int64_t now_ns, std::span<ButtonEdge> out) {
    if (fifo_) {
        char buf[128];
        for (;;) {
            const ssize_t n = ::read(fifo_.get(), buf, sizeof buf);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            for (ssize_t i = 0; i < n; ++i) {
                const char c = buf[i];
                if (c != '\n') {
                    if (line_len_ < sizeof line_ - 1) line_[line_len_++] = c;
                    continue;
                }
                const std::string_view cmd = trim(std::string_view(line_, line_len_));
                line_len_ = 0;
                if (cmd == "press") fifo_pending_.push_back({true, now_ns});
                else if (cmd == "release") fifo_pending_.push_back({false, now_ns});
                else if (cmd == "click") {
                    fifo_pending_.push_back({true, now_ns});
                    fifo_pending_.push_back({false, now_ns + 100 * kNsPerMs});
                } else if (cmd.substr(0, 5) == "hold ") {
                    int64_t hold = 0;
                    if (parse_seconds(trim(cmd.substr(5)), hold)) {
                        fifo_pending_.push_back({true, now_ns});
                        fifo_pending_.push_back({false, now_ns + hold});
                    }
                }
            }
        }
    }
    std::size_t n = 0;
    while (n < out.size()) {
        // The earlier of the script's next event and the FIFO's.
        const bool script_due = based_ && next_ < timeline_.size() && timeline_[next_].timestamp_ns <= now_ns;
        auto fifo_it = std::min_element(fifo_pending_.begin(), fifo_pending_.end(),
                                        [](const ButtonEdge& a, const ButtonEdge& b) {
                                            return a.timestamp_ns < b.timestamp_ns;
                                        });
        const bool fifo_due = fifo_it != fifo_pending_.end() && fifo_it->timestamp_ns <= now_ns;
        if (!script_due && !fifo_due) break;
        if (script_due && (!fifo_due || timeline_[next_].timestamp_ns <= fifo_it->timestamp_ns)) {
            out[n++] = timeline_[next_++];
        } else {
            out[n++] = *fifo_it;
            fifo_pending_.erase(fifo_it);
        }
    }
    return n;
}

}  // namespace easecam::hal
