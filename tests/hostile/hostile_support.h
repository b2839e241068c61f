// What the hostile tests share: the host tool's command line and waiting for a path to appear.
#pragma once

#include <sys/stat.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace easecam::test {

inline std::vector<std::string> host_tool(std::vector<std::string> args) {
    args.insert(args.begin(), EASECAM_HOST_TOOL);
    return args;
}

// True once `path` exists (a link's symlink, say), false after `timeout_ms`.
inline bool wait_for(const std::string& path, int timeout_ms) {
    for (int waited = 0; waited < timeout_ms; waited += 20) {
        struct stat st {};
        if (::lstat(path.c_str(), &st) == 0) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

}  // namespace easecam::test
