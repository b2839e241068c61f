#pragma once

#include <string>

namespace easecam::host {

// The operator's local take library: $EASECAM_LIBRARY, else $XDG_DATA_HOME/easecam/takes,
// else ~/.local/share/easecam/takes.
std::string default_library_dir();

}  // namespace easecam::host
