// Running the real programs (easecamd, easecam) from tests: wait for one with its output
// captured, or start one in the background and kill it.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace easecam::test {

struct ProcessResult {
    int exit_code = -1;   // -1 when killed by a signal
    int signal = 0;
    std::string out;      // standard output
    std::string err;      // standard error
};

// Runs argv[0] (a path) with the arguments, waits at most `timeout_s` (then SIGKILL).
ProcessResult run_process(const std::vector<std::string>& argv, int timeout_s = 120);

// Starts a process with stdout/stderr sent to `log_path` (or /dev/null); returns its pid.
pid_t spawn_process(const std::vector<std::string>& argv, const std::string& log_path = {});

}  // namespace easecam::test
