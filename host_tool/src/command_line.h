// The habits every `easecam` command shares on the command line (docs/cli.md): `easecam help
// [COMMAND]`, "did you mean …" for a mistyped command or option, and one shape for every error,
// CLI11's own included: "easecam <command>: <message>", exit status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "commands.h"

namespace easecam::host {

// The names in `known` closest to `typed` (edit distance with transpositions, or `typed` a
// prefix of at least 3 characters), best first; empty when none is close enough to be a typo.
// Leading dashes are compared too, so "-format" finds "--format".
std::vector<std::string> closest_names(const std::string& typed, const std::vector<std::string>& known);

// Adds `easecam help [COMMAND...]`: the help of easecam, or of one command (`help config set`).
void register_help(CLI::App& app, CommandResult& result);

// Parses argv and runs the command chosen; returns the process exit code. Help and version go
// to stdout; a parse error to stderr as one line per problem with the command's prefix.
int run_command_line(CLI::App& app, const CommandResult& result, int argc, const char* const* argv);

}  // namespace easecam::host
