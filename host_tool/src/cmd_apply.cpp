// `easecam apply TAKE --from XS --to XE`: the parameter curve of SPEC eq. (4) as a table
// (frame, seconds, P, one column per channel), on standard output or into a CSV file.
#include "apply_options.h"
#include "commands.h"
#include "host_io.h"

namespace easecam::host {

namespace {

struct ApplyCommandArgs {
    std::string take;
    CurveChoices choices;
    ApplyArgs apply;
    std::string output = "-";
};

int run_apply(const ApplyCommandArgs& a) {
    auto d = load_and_derive("apply", a.take, a.choices);
    if (!d) return kExitUsage;
    auto req = build_request(*d, a.apply);
    if (!req) {
        report_error("apply", req.error().message);
        return kExitUsage;
    }
    auto text = render_export(req->fit || req->eased ? "json" : "csv", *req);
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
    cmd->add_option("TAKE", args->take, "Take folder, analysis JSON, curve JSON or curve CSV")->required();
    cmd->add_option("-o,--output", args->output, "Output file ('-' = standard output)")
        ->check(non_empty_name("output file"))
        ->capture_default_str();
    add_curve_options(*cmd, args->choices);
    add_apply_options(*cmd, args->apply);
    cmd->callback([args, &result] { result.exit_code = run_apply(*args); });
}

}  // namespace easecam::host
