// Small file helpers of the host tool's commands.
#pragma once

#include <string>

#include "easecam/common/expected.h"

namespace easecam::host {

// Writes `content` to `path` ("-" = standard output), replacing the file through a temporary
// in the same folder so a failed write never leaves half a file behind.
Status write_output(const std::string& path, const std::string& content);

// Prints "easecam <command>: <message>" on stderr.
void report_error(const std::string& command, const std::string& message);

}  // namespace easecam::host
