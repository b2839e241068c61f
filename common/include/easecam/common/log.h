// Logging to stderr with levels, for easecamd and its backends. Lines are formatted into a fixed
// buffer (no allocation), so logging is allowed on the per-frame path. Under systemd (stderr
// connected to the journal, $JOURNAL_STREAM) each line carries a "<N>" priority prefix that
// journald turns into the entry's level; elsewhere "easecamd: warning: ..." is printed.
#pragma once

#include <cstdarg>

namespace easecam::log {

enum class Level { kError = 0, kWarning = 1, kInfo = 2, kDebug = 3 };

// The program name of every line, the level below which lines are dropped, and a sink for tests
// (nullptr: stderr).
void set_program(const char* name);
void set_level(Level level);
Level level();
bool enabled(Level level);
using Sink = void (*)(Level level, const char* line, void* context);
void set_sink(Sink sink, void* context);

// Parses "error", "warning", "info", "debug"; false for anything else.
bool parse_level(const char* text, Level& out);

void write(Level level, const char* format, ...) __attribute__((format(printf, 2, 3)));
void vwrite(Level level, const char* format, va_list args);

}  // namespace easecam::log

#define EC_LOG(level, ...)                                                        \
    do {                                                                          \
        if (::easecam::log::enabled(level)) ::easecam::log::write(level, __VA_ARGS__); \
    } while (0)
#define EC_ERROR(...) EC_LOG(::easecam::log::Level::kError, __VA_ARGS__)
#define EC_WARN(...) EC_LOG(::easecam::log::Level::kWarning, __VA_ARGS__)
#define EC_INFO(...) EC_LOG(::easecam::log::Level::kInfo, __VA_ARGS__)
#define EC_DEBUG(...) EC_LOG(::easecam::log::Level::kDebug, __VA_ARGS__)
