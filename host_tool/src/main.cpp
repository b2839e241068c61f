// easecam: the operator's host tool. See `easecam help` and docs/cli.md.
#include "command_line.h"
#include "commands.h"

int main(int argc, char** argv) {
    // Named here, so the usage line says `easecam` however the program was started (argv[0]).
    CLI::App app{"easecam: gesture timing curves from the easecam appliance or a video file", "easecam"};
    app.require_subcommand(1);
    app.set_version_flag("--version", EASECAM_VERSION);
    easecam::host::CommandResult result;
    easecam::host::register_extract(app, result);
    easecam::host::register_curve(app, result);
    easecam::host::register_apply(app, result);
    easecam::host::register_export(app, result);
    easecam::host::register_compare(app, result);
    easecam::host::register_plot(app, result);
    easecam::host::register_show(app, result);
    easecam::host::register_devices(app, result);
    easecam::host::register_info(app, result);
    easecam::host::register_list(app, result);
    easecam::host::register_pull(app, result);
    easecam::host::register_rm(app, result);
    easecam::host::register_record(app, result);
    easecam::host::register_watch(app, result);
    easecam::host::register_config(app, result);
    easecam::host::register_cut(app, result);
    easecam::host::register_serve(app, result);
    easecam::host::register_completion(app, result);
    easecam::host::register_help(app, result);
    return easecam::host::run_command_line(app, result, argc, argv);
}
