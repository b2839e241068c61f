// `easecam apply TAKE --from XS --to XE`: the parameter curve of SPEC eq. (4) as a table
// (frame, seconds, P, one column per channel), on standard output or into a CSV file.
#include "apply_options.h"
#include "commands.h"
#include "host_io.h"
#include "host_paths.h"

namespace easecam::host {

namespace {

struct ApplyCommandArgs {
    std::string take;
    std::string library;  // where a take id is looked up (-L)
    CurveChoices choices;
    ApplyArgs apply;
    std::string output = "-";
    bool json = false;
};

int run_apply(const ApplyCommandArgs& a) {
    auto d = load_and_derive("apply", a.take, a.library, a.choices);
    if (!d) return kExitUsage;
    const std::string format = a.json || a.apply.keys != "baked" ? "json" : "csv";
    auto req = build_request(*d, a.apply, format);
    if (!req) {
        report_error("apply", req.error().message);
        return kExitUsage;
    }
    auto text = render_export(format, *req);
    if (!text) {
        report_error("apply", text.error().message);
        return kExitUsage;
    }
    if (auto st = write_output(a.output, *text); !st) {
        report_error("apply", st.error().message);
        return kExitFailure;
    }
    return kExitOk;
}

}  // namespace

void register_apply(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ApplyCommandArgs>();
    CLI::App* cmd = app.add_subcommand(
        "apply", "Apply a take's timing curve to keyframe values (SPEC eq. 4): CSV table, or JSON with --keys fit");
    cmd->add_option("TAKE", args->take, kTakeArgumentHelp)->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_option("-o,--output", args->output, "Output file ('-' = standard output)")
        ->check(non_empty_name("output file"))
        ->capture_default_str();
    cmd->add_flag("--json", args->json,
                  "Print the curve as JSON (export's json format: samples, and the fit with --keys fit) instead of CSV");
    add_curve_options(*cmd, args->choices);
    add_apply_options(*cmd, args->apply);
    cmd->callback([args, &result] { result.exit_code = run_apply(*args); });
}

}  // namespace easecam::host
