// `easecam export TAKE --format F --from XS --to XE [--frames F] [--fps R] [--start S] -o FILE`:
// the parameter curve written in an animation package's format (docs/exports.md).
#include <fmt/format.h>

#include "apply_options.h"
#include "command_line.h"
#include "export_file.h"
#include "commands.h"
#include "host_io.h"
#include "host_paths.h"

namespace easecam::host {

namespace {

struct ExportArgs {
    std::string take;
    std::string library;  // where a take id is looked up (-L)
    CurveChoices choices;
    ApplyArgs apply;
    std::string format;
    std::string output;
    std::string ae_size = "1920x1080";
    std::string maya_linear_unit = "scene";
    bool json = false;
};

// What `export --json` prints on stdout: the file written and its keys (the human line's facts).
nlohmann::json export_summary(const std::string& output, const ExportFormat& format, const ExportRequest& req,
                              const std::vector<std::string>& warnings) {
    nlohmann::json j{{"file", output},
                     {"format", format.name},
                     {"start_frame", req.curve.start_frame},
                     {"end_frame", req.curve.start_frame + req.curve.frames()},
                     {"fps", req.curve.fps},
                     {"channels", req.curve.channels()},
                     {"keys", req.fit ? "fit" : "baked"},
                     {"key_count", req.fit ? req.fit->keys.size() : static_cast<std::size_t>(req.curve.samples())},
                     {"warnings", warnings}};
    if (req.fit)
        j["fit"] = {{"max_error", req.fit->max_error},
                    {"tolerance", req.fit->tolerance},
                    {"within_tolerance", req.fit->within_tolerance}};
    return j;
}

int run_export(const ExportArgs& a) {
    const ExportFormat* format = a.format.empty() ? format_for_path(a.output) : find_format(a.format);
    if (!format) {
        report_error("export", a.format.empty() ? "give --format (the output name '" + a.output +
                                                      "' does not imply one; see --list-formats)"
                                                : unknown_format_message(a.format));
        return kExitUsage;
    }
    if (a.json && a.output == "-")
        return report_error("export", "--json prints on standard output, which -o - already fills; give -o FILE",
                            kExitUsage);
    auto take = load_take(a.take, a.library);
    if (!take) return report_error("export", take.error().message, kExitUsage);
    const ExportOptions options{a.choices, a.apply, format->name, a.ae_size, a.maya_linear_unit};
    auto rendered = render_take_export(*take, options);
    if (!rendered) return report_error("export", rendered.error().message, kExitUsage);
    const ExportRequest* req = &rendered->request;
    if (auto st = write_output(a.output, rendered->bytes); !st) {
        report_error("export", st.error().message);
        return kExitFailure;
    }
    // On stderr, so `-o -` keeps standard output the file alone.
    for (const std::string& warning : rendered->warnings) report_error("export", "warning: " + warning);
    if (a.json) {
        fmt::print("{}\n", export_summary(a.output, *format, *req, rendered->warnings).dump(1));
    } else if (a.output != "-") {
        fmt::print("{}: {} ({}), frames {}..{} at {:g} fps, {} channel(s)", a.output, format->name,
                   format->description, req->curve.start_frame, req->curve.start_frame + req->curve.frames(),
                   req->curve.fps, req->curve.channels());
        if (req->eased)
            fmt::print(", {} eased keys{}, max error {:.2g} of the move (tolerance {:g}{})", req->eased->keys.size(),
                       req->eased->one_bezier ? " (one cubic Bezier)" : "", req->eased->max_error,
                       req->eased->tolerance, req->eased->within_tolerance ? "" : ", NOT met");
        else if (req->fit)
            fmt::print(", {} fitted keys, max error {:.2g} of the move (tolerance {:g}{})", req->fit->keys.size(),
                       req->fit->max_error, req->fit->tolerance, req->fit->within_tolerance ? "" : ", NOT met");
        else
            fmt::print(", {} baked keys", req->curve.samples());
        fmt::print("\n");
    }
    return kExitOk;
}

}  // namespace

void register_export(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ExportArgs>();
    CLI::App* cmd = app.add_subcommand("export", "Write a take's parameter curve for an animation package "
                                                 "(glTF, Blender, Maya, LightWave, Nuke/Houdini, USD, AE, CSV, JSON)");
    cmd->add_option("TAKE", args->take, kTakeArgumentHelp)->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_option("--format", args->format, "Output format (default: from the -o extension)");
    cmd->add_option("-o,--output", args->output, "Output file ('-' = standard output)")
        ->check(non_empty_name("output file"))
        ->required();
    cmd->add_flag("--json", args->json,
                  "Print what was written as one JSON object on stdout (file, format, frames, keys, warnings) "
                  "instead of the summary line");
    cmd->add_option("--ae-size", args->ae_size, "After Effects source size WxH in pixels")->capture_default_str();
    std::vector<std::string> units{"scene"};
    for (const std::string& u : maya_linear_units()) units.push_back(u);
    cmd->add_option("--maya-linear-unit", args->maya_linear_unit,
                    "Maya .anim linearUnit: scene = none written, values land in the scene's working unit "
                    "(cm by default); or mm, cm, m, km, in, ft, yd, mi")
        ->check(CLI::IsMember(units))
        ->capture_default_str();
    cmd->add_flag_callback(
        "--list-formats",
        [] {
            for (const ExportFormat& f : export_formats())
                fmt::print("{:<13} {:<6} {} [baked{}{}]\n", f.name, f.extension, f.description,
                           f.fitted_keys ? ", fit" : "", f.eased_handles ? ", eased" : "");
            throw CLI::Success();
        },
        "List the formats and exit");
    add_curve_options(*cmd, args->choices);
    add_apply_options(*cmd, args->apply);
    cmd->callback([args, &result] { result.exit_code = run_export(*args); });
}

}  // namespace easecam::host
