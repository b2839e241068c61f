// Fuzz target: the simulation's button script, parsed, placed on a timeline (frame periods from
// 1/240 s to 1 s) and played out to the end; then the same bytes as FIFO commands.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

#include "easecam/hal/scripted_button.h"
#include "fuzz_support.h"
#include "fuzz_targets.h"

namespace easecam::fuzz {

namespace {

void play_out(hal::ScriptedButton& button, int64_t start_ns) {
    hal::ButtonEdge edges[16];
    int64_t now = start_ns;
    for (int turns = 0; turns < 100000; ++turns) {
        auto n = button.read_edges(now, edges);
        if (!n) return;
        for (std::size_t i = 1; i < n.value(); ++i)
            if (edges[i].timestamp_ns < edges[i - 1].timestamp_ns) __builtin_trap();  // in time order
        const int64_t due = button.next_due_ns();
        if (due == hal::kNever) return;
        now = due > now ? due : now;
    }
}

}  // namespace

int button_script(const uint8_t* data, std::size_t size) {
    const std::string_view text = as_text(data, size);
    auto events = hal::parse_button_script(text, "fuzz.btn");
    if (events) {
        const int64_t period_ns = hal::kNsPerSecond / (1 + (size % 240));
        hal::ScriptedButton button(std::move(events.value()), "fuzz.btn");
        button.set_time_base(123 * hal::kNsPerSecond, period_ns);
        play_out(button, 0);
        if (!button.script_done()) __builtin_trap();
    }

    // The control FIFO: the same bytes as commands (at most what a pipe holds at once).
    static const std::string fifo = scratch_dir() + "/button.fifo";
    hal::ScriptedButton live({}, "fifo");
    if (!live.open_fifo(fifo)) return 0;
    const int writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (writer < 0) return 0;
    (void)!::write(writer, text.data(), text.size() < 60000 ? text.size() : 60000);
    ::close(writer);
    play_out(live, hal::kNsPerSecond);
    return 0;
}

}  // namespace easecam::fuzz
