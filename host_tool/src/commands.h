// Each subcommand of `easecam` registers itself on the CLI11 app through one of these.
// A command's callback returns the process exit code (see docs/cli.md):
//   0 success, 1 the operation failed (message on stderr), 2 bad usage or bad input file.
#pragma once

#include <CLI/CLI.hpp>

namespace easecam::host {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Where a command stores its exit code; main() returns it.
struct CommandResult {
    int exit_code = kExitOk;
};

void register_extract(CLI::App& app, CommandResult& result);
void register_curve(CLI::App& app, CommandResult& result);
void register_apply(CLI::App& app, CommandResult& result);
void register_export(CLI::App& app, CommandResult& result);
void register_compare(CLI::App& app, CommandResult& result);
void register_plot(CLI::App& app, CommandResult& result);
void register_show(CLI::App& app, CommandResult& result);
// The appliance over the USB link (issue 4; docs/cli.md).
void register_devices(CLI::App& app, CommandResult& result);
void register_info(CLI::App& app, CommandResult& result);
void register_list(CLI::App& app, CommandResult& result);
void register_pull(CLI::App& app, CommandResult& result);
void register_rm(CLI::App& app, CommandResult& result);
void register_record(CLI::App& app, CommandResult& result);
void register_watch(CLI::App& app, CommandResult& result);
void register_config(CLI::App& app, CommandResult& result);
// Re-cutting a stored take, and the take library as a local web page (docs/web.md).
void register_cut(CLI::App& app, CommandResult& result);
void register_serve(CLI::App& app, CommandResult& result);
// Hidden: prints the bash or zsh completion script made from the commands above (packaging).
void register_completion(CLI::App& app, CommandResult& result);

}  // namespace easecam::host
