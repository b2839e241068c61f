// easecam: the operator's host tool. See `easecam --help` and docs/cli.md.
#include <cstdio>

#include "commands.h"

int main(int argc, char** argv) {
    CLI::App app{"easecam: gesture timing curves from the easecam appliance or a video file"};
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
    easecam::host::register_completion(app, result);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::Success& e) {  // e.g. export --list-formats
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return easecam::host::kExitUsage;
    }
    return result.exit_code;
}
