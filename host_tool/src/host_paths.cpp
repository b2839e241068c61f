// Where the host tool keeps things by default (docs/cli.md, "Library").
#include "host_paths.h"

#include <cstdlib>

#include "host_io.h"

namespace easecam::host {

std::string default_library_dir() {
    if (const char* env = std::getenv("EASECAM_LIBRARY"); env && *env) return env;
    if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg)
        return std::string(xdg) + "/easecam/takes";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::string(home) + "/.local/share/easecam/takes";
    return "easecam-takes";
}

void add_library_option(CLI::App& cmd, std::string& library, const std::string& help) {
    cmd.add_option("-o,--library", library, help)
        ->check(non_empty_name("library folder"))
        ->type_name("DIR");
}

}  // namespace easecam::host
