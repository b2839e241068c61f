#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace easecam::host {

// The operator's local take library: $EASECAM_LIBRARY, else $XDG_DATA_HOME/easecam/takes,
// else ~/.local/share/easecam/takes.
std::string default_library_dir();

// Adds -o,--library to `cmd`. An empty name is refused (it used to mean the default library,
// silently); without the option `library` stays empty and means default_library_dir().
void add_library_option(CLI::App& cmd, std::string& library, const std::string& help);

}  // namespace easecam::host
