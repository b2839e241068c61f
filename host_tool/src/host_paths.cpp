// Where the host tool keeps things by default (docs/cli.md, "Library").
#include "host_paths.h"

#include <cstdlib>

namespace easecam::host {

std::string default_library_dir() {
    if (const char* env = std::getenv("EASECAM_LIBRARY"); env && *env) return env;
    if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg)
        return std::string(xdg) + "/easecam/takes";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::string(home) + "/.local/share/easecam/takes";
    return "easecam-takes";
}

}  // namespace easecam::host
