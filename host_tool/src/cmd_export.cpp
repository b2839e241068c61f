// `easecam export TAKE --format F --from XS --to XE [--frames F] [--fps R] [--start S] -o FILE`:
// the parameter curve written in an animation package's format (docs/exports.md).
#include <fmt/format.h>

#include "apply_options.h"
#include "commands.h"
#include "host_io.h"

namespace easecam::host {

namespace {

struct ExportArgs {
    std::string take;
    CurveChoices choices;
    ApplyArgs apply;
    std::string format;
    std::string output;
    std::string ae_size = "1920x1080";
    std::string maya_linear_unit = "scene";
};

int run_export(const ExportArgs& a) {
    const ExportFormat* format = a.format.empty() ? format_for_path(a.output) : find_format(a.format);
    if (!format) {
        report_error("export", a.format.empty() ? "give --format (the output name '" + a.output +
                                                      "' does not imply one; see --list-formats)"
                                                : "unknown --format '" + a.format + "' (see --list-formats)");
        return kExitUsage;
    }
    auto d = load_and_derive("export", a.take, a.choices);
    if (!d) return kExitUsage;
    auto req = build_request(*d, a.apply, format->eased_handles.value_or(HandleLength::free));
    if (!req) {
        report_error("export", req.error().message);
        return kExitUsage;
    }
    int w = 0, h = 0;
    if (std::sscanf(a.ae_size.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0) {
        report_error("export", "--ae-size '" + a.ae_size + "' is not WxH");
        return kExitUsage;
    }
    req->ae_width = w;
    req->ae_height = h;
    if (a.maya_linear_unit != "scene") req->maya_linear_unit = a.maya_linear_unit;
    auto text = render_export(format->name, *req);
    if (!text) {
        report_error("export", text.error().message);
        return kExitUsage;
    }
    if (auto st = write_output(a.output, *text); !st) {
        report_error("export", st.error().message);
        return kExitFailure;
    }
    // On stderr, so `-o -` keeps standard output the file alone.
    const double take_fps = d->derivation.value("take_fps", 0.0);
    for (const std::string& warning : export_warnings(format->name, *req, take_fps, a.choices.fps.has_value()))
        report_error("export", "warning: " + warning);
    if (a.output != "-") {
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
    cmd->add_option("TAKE", args->take, "Take folder, analysis JSON, curve JSON or curve CSV")->required();
    cmd->add_option("--format", args->format, "Output format (default: from the -o extension)");
    cmd->add_option("-o,--output", args->output, "Output file ('-' = standard output)")
        ->check(non_empty_name("output file"))
        ->required();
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
