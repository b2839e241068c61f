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

std::string library_or_default(const std::string& given) { return given.empty() ? default_library_dir() : given; }

void add_library_option(CLI::App& cmd, std::string& library, const std::string& help, OldLibrarySpelling old) {
    cmd.add_option("-L,--library", library, help)->check(non_empty_name("library folder"))->type_name("DIR");
    if (old != OldLibrarySpelling::dash_o) return;
    const std::string command = cmd.get_name();
    cmd.add_option_function<std::string>(
           "-o",
           [&library, command](const std::string& dir) {
               report_error(command, "-o is deprecated for the library, use -L/--library (-o names an output file)");
               // CLI11 stores -L first (the options' order), so both given is seen here either way.
               if (!library.empty()) throw CLI::ValidationError("-o", "give the library once, with -L/--library");
               library = dir;
           },
           "Deprecated spelling of -L/--library")
        ->check(non_empty_name("library folder"))
        ->type_name("DIR")
        ->group("");  // hidden: --help shows the one spelling
}

}  // namespace easecam::host
