#include "easecam/common/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace easecam::log {

namespace {

const char* g_program = "easecam";
std::atomic<int> g_level{static_cast<int>(Level::kInfo)};
Sink g_sink = nullptr;
void* g_sink_context = nullptr;

const char* level_name(Level l) {
    switch (l) {
        case Level::kError: return "error";
        case Level::kWarning: return "warning";
        case Level::kInfo: return "info";
        case Level::kDebug: return "debug";
    }
    return "?";
}

// syslog priorities journald understands as a "<N>" line prefix.
int journal_priority(Level l) {
    switch (l) {
        case Level::kError: return 3;
        case Level::kWarning: return 4;
        case Level::kInfo: return 6;
        case Level::kDebug: return 7;
    }
    return 6;
}

bool stderr_is_journal() {
    static const bool journal = std::getenv("JOURNAL_STREAM") != nullptr;
    return journal;
}

}  // namespace

void set_program(const char* name) { g_program = name; }
void set_level(Level l) { g_level.store(static_cast<int>(l)); }
Level level() { return static_cast<Level>(g_level.load()); }
bool enabled(Level l) { return static_cast<int>(l) <= g_level.load(); }
void set_sink(Sink sink, void* context) {
    g_sink = sink;
    g_sink_context = context;
}

bool parse_level(const char* text, Level& out) {
    for (Level l : {Level::kError, Level::kWarning, Level::kInfo, Level::kDebug})
        if (std::strcmp(text, level_name(l)) == 0) {
            out = l;
            return true;
        }
    return false;
}

void vwrite(Level l, const char* format, va_list args) {
    char line[1024];
    int n = 0;
    if (g_sink) n = 0;
    else if (stderr_is_journal()) n = std::snprintf(line, sizeof line, "<%d>", journal_priority(l));
    else n = std::snprintf(line, sizeof line, "%s: %s: ", g_program, level_name(l));
    if (n < 0) n = 0;
    const int m = std::vsnprintf(line + n, sizeof line - static_cast<std::size_t>(n) - 1, format, args);
    std::size_t len = static_cast<std::size_t>(n) + (m < 0 ? 0 : static_cast<std::size_t>(m));
    if (len > sizeof line - 2) len = sizeof line - 2;
    if (g_sink) {
        line[len] = '\0';
        g_sink(l, line, g_sink_context);
        return;
    }
    line[len++] = '\n';
    // One write() per line so that lines from several processes do not interleave.
    (void)!::write(STDERR_FILENO, line, len);
}

void write(Level l, const char* format, ...) {
    va_list args;
    va_start(args, format);
    vwrite(l, format, args);
    va_end(args);
}

}  // namespace easecam::log
