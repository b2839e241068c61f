#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace easecam::host {

// The operator's local take library: $EASECAM_LIBRARY, else $XDG_DATA_HOME/easecam/takes,
// else ~/.local/share/easecam/takes.
std::string default_library_dir();

// The help of every TAKE argument and of the -L option that looks its ids up.
inline const std::string kTakeArgumentHelp =
    "Take folder, analysis JSON, curve JSON or curve CSV, or a take id in the library (take-000001 or 1)";
inline const std::string kTakeLibraryHelp =
    "Library where take ids are looked up (default: $EASECAM_LIBRARY, else ~/.local/share/easecam/takes)";

// `given` (-L/--library), or default_library_dir() when it was not given.
std::string library_or_default(const std::string& given);

// How a command spelt its library option before issue 20 made it -L/--library everywhere.
enum class OldLibrarySpelling { none, dash_o };

// Adds -L,--library to `cmd`. An empty name is refused (it used to mean the default library,
// silently); without the option `library` stays empty and means default_library_dir(). With
// OldLibrarySpelling::dash_o, `-o DIR` still works (hidden from --help), saying on stderr that
// it is deprecated: -o names an output file everywhere else.
void add_library_option(CLI::App& cmd, std::string& library, const std::string& help,
                        OldLibrarySpelling old = OldLibrarySpelling::none);

}  // namespace easecam::host
