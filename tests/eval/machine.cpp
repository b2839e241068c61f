#include "eval/machine.h"

#include <fstream>
#include <thread>

#include "eval/peer_flow.h"

#ifndef EASECAM_BUILD_TYPE
#define EASECAM_BUILD_TYPE "unknown"
#endif

namespace easecam::eval {

std::string machine_summary() {
    std::string cpu = "unknown CPU";
    std::ifstream info("/proc/cpuinfo");
    for (std::string line; std::getline(info, line);)
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) cpu = line.substr(colon + 2);
            break;
        }
    std::string s = cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical cores; GCC " +
                    __VERSION__ + ", " + EASECAM_BUILD_TYPE + " build";
    const std::string cv = peers_version();
    s += cv.empty() ? "; no OpenCV" : "; " + cv + " (one thread)";
    return s;
}

}  // namespace easecam::eval
