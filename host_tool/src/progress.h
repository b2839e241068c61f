// The pull progress bar on stderr: bytes, rate and time left, redrawn at most ten times a
// second, and only when stderr is a terminal (piped, the command stays quiet).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "take_library.h"

namespace easecam::host {

class ProgressBar {
public:
    explicit ProgressBar(bool enabled);
    ~ProgressBar() { clear(); }
    void update(const PullProgress& p);
    // A line that must stay visible (the bar is redrawn below it).
    void note(const std::string& line);
    void clear();
    bool enabled() const { return enabled_; }

    // One bar line as drawn (for tests): `elapsed_s` since the start of the run.
    static std::string render(const PullProgress& p, double elapsed_s, int width = 80);

private:
    bool enabled_;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace easecam::host
