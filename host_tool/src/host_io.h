// Small file helpers of the host tool's commands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "commands.h"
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

// "easecam <command>: ", the one prefix of every error and warning line ("easecam: " when no
// command was recognised). report_error() and the command-line parser's errors both use it.
std::string message_prefix(const std::string& command);

// CLI11 checks with a message a user can read: CLI::PositiveNumber says "Value -1 not in range
// 0.000000 to 179769313486231570814527...".
CLI::Validator positive_number();      // "must be a number above 0, not '-1'"
CLI::Validator non_negative_number();  // "must be a number of at least 0, not '-1'"

// Prints "easecam <command>: <message>" on stderr and returns `code` (for `return report_error(...)`).
int report_error(const std::string& command, const std::string& message, int code = kExitFailure);

}  // namespace easecam::host
