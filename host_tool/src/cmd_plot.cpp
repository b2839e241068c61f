// `easecam plot TAKE... -o FILE.svg|png`: the paper's figures for one take or a few side by side.
#include <filesystem>
#include <fmt/format.h>

#include "apply_options.h"
#include "commands.h"
#include "host_io.h"
#include "host_paths.h"
#include "plot.h"

namespace easecam::host {

namespace {

struct PlotArgs {
    std::vector<std::string> takes;
    std::string library;  // where take ids are looked up (-L)
    CurveChoices choices;
    std::string reference;
    std::string align = "auto";
    std::string from = "0", to = "1";
    std::string output;
};

int run_plot(const PlotArgs& a) {
    const std::string ext = std::filesystem::path(a.output).extension().string();
    if (ext != ".svg" && ext != ".png") {
        report_error("plot", "-o " + a.output + ": the plot file must end in .svg or .png");
        return kExitUsage;
    }
    auto how = parse_alignment(a.align);
    if (!how) {
        report_error("plot", how.error().message);
        return kExitUsage;
    }
    std::optional<TakeInput> ref;
    if (!a.reference.empty()) {
        auto r = load_take(a.reference, a.library);
        if (!r || r->timing.empty()) {
            report_error("plot", r ? a.reference + ": holds no timing curve" : r.error().message);
            return kExitUsage;
        }
        ref = std::move(*r);
    }
    std::vector<PlotColumn> columns;
    for (const std::string& path : a.takes) {
        PlotColumn col;
        auto d = load_and_derive("plot", path, a.library, a.choices, &col.take);
        if (!d) return kExitUsage;
        col.curve = std::move(*d);
        auto from = parse_value_list(a.from, "--from");
        auto to = parse_value_list(a.to, "--to");
        if (!from || !to) {
            report_error("plot", !from ? from.error().message : to.error().message);
            return kExitUsage;
        }
        auto param = apply_timing(col.curve.p, KeyValues{*from, *to}, col.curve.fps, 0);
        if (!param) {
            report_error("plot", param.error().message);
            return kExitUsage;
        }
        col.parameter = std::move(*param);
        if (ref) {
            col.reference = ref->timing;
            col.reference_name = ref->name;
            auto c = compare_curves(col.curve.p, ref->timing, *how);
            if (c) {
                col.comparison = *c;
                fmt::print("{}: r = {:.4f} against {} (aligned at the {})\n", col.take.name, c->r, ref->name,
                           to_string(c->alignment));
            }
        }
        columns.push_back(std::move(col));
    }
    if (auto st = render_plot(columns, a.output); !st) {
        report_error("plot", st.error().message);
        return kExitFailure;
    }
    fmt::print("{}: {} take(s) plotted\n", a.output, columns.size());
    return kExitOk;
}

}  // namespace

void register_plot(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<PlotArgs>();
    CLI::App* cmd = app.add_subcommand("plot", "Plot takes side by side: speed with offset and segment, timing "
                                               "curve (and reference, r), parameter curve; SVG or PNG");
    cmd->add_option("TAKE", args->takes, "One or more takes (folders, analysis/curve JSON, curve CSV, take ids)")->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_option("-o,--output", args->output, "Output file, .svg or .png")->required();
    cmd->add_option("--reference", args->reference, "Reference timing curve to overlay, with r printed");
    cmd->add_option("--align", args->align, "Alignment for r: auto, start, end, resample")->capture_default_str();
    cmd->add_option("--from", args->from, "Key value(s) at the start for the parameter curve")->capture_default_str();
    cmd->add_option("--to", args->to, "Key value(s) at the end for the parameter curve")->capture_default_str();
    add_curve_options(*cmd, args->choices);
    cmd->callback([args, &result] { result.exit_code = run_plot(*args); });
}

}  // namespace easecam::host
