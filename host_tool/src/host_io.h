// Small file helpers of the host tool's commands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "easecam/common/expected.h"

namespace easecam::host {

// Writes `content` to `path` ("-" = standard output), replacing a regular file through a
// temporary in the same folder so a failed write never leaves half a file behind. A character
// device (/dev/null) or a FIFO is written in place, never replaced; a FIFO without a reader, a
// folder, a block device or a socket is refused with a message, as is an empty path.
Status write_output(const std::string& path, const std::string& content);

// A CLI11 check refusing an empty file or folder name ("-o ''" used to mean "not given", or
// fell through to a confusing error): `what` names it in the message, e.g. "output file".
CLI::Validator non_empty_name(const std::string& what);

// Prints "easecam <command>: <message>" on stderr.
void report_error(const std::string& command, const std::string& message);

}  // namespace easecam::host
