// Child processes for the simulation tests: the real easecamd, easecam and the fault relay,
// each with stdout and stderr going to files.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace easecam::test {

class Child {
public:
    // Starts argv[0] (a path) with the arguments; output goes to the two files.
    Child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path);
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;
    ~Child();  // SIGTERM, then SIGKILL after 2 s, if still running
    bool started() const { return pid_ > 0; }
    // Exit status (or 128 + signal); -1 when still running after `timeout_ms`.
    int wait(int timeout_ms);
    void terminate();

private:
    pid_t pid_ = -1;
    int status_ = -1;
};

struct RunResult {
    int status = -1;
    std::string out;
    std::string err;
};

// Whether `path` exists (a link the daemon made, a file it stored; lstat: a dangling link counts).
bool path_exists(const std::string& path);
// Waits up to `timeout_ms` for `path` to exist, polling every 10 ms.
bool wait_for_path(const std::string& path, int timeout_ms);

// Runs a command to its end (at most `timeout_ms`; killed then, status -1).
RunResult run_command(const std::vector<std::string>& argv, const std::string& scratch, int timeout_ms = 120000);

}  // namespace easecam::test
