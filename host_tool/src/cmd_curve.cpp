// `easecam curve TAKE`: the timing curve with the designer's choices, a summary, the fitted
// keys and the nearest named eases; optionally written as JSON (readable back as a TAKE) and CSV.
#include <fmt/format.h>

#include "commands.h"
#include "curve_ease.h"
#include "curve_fit.h"
#include "curve_options.h"
#include "host_io.h"
#include "host_paths.h"

namespace easecam::host {

namespace {

struct CurveArgs {
    std::string take;
    std::string library;  // where a take id is looked up (-L)
    CurveChoices choices;
    std::string json_out, csv_out;
    double tolerance = 0.002;
    double ease_tolerance = 0.01;
    int eases = 3;
    bool json = false;
};

std::string curve_csv(const TimingCurve& p) {
    const std::vector<double> cum = cumulative(p);
    std::string out = "i,p,P\n";
    for (std::size_t i = 0; i < p.size(); ++i) out += fmt::format("{},{:.12g},{:.12g}\n", i + 1, p[i], cum[i + 1]);
    return out;
}

// The curve JSON of --json and --json-out: a TAKE for the other commands, with figures, fit and eases.
nlohmann::json curve_document(const DerivedCurve& d, const CurveFigures& fig, const CurveFit& fit,
                              const std::vector<EaseMatch>& eases, const EaseMatch& bezier) {
    nlohmann::json j = curve_to_json(d.p, d.fps, d.name, d.derivation);
    j["figures"] = {{"shape", fig.shape}, {"peak_frame", fig.peak_frame}, {"peak", fig.peak},
                    {"centroid", fig.centroid}, {"half_time", fig.half_time}};
    nlohmann::json keys = nlohmann::json::array();
    for (const FitKey& k : fit.keys) keys.push_back({{"frame", k.frame}, {"P", k.value}, {"slope", k.slope}});
    j["fit"] = {{"tolerance", fit.tolerance}, {"max_error", fit.max_error}, {"keys", keys}};
    nlohmann::json named = nlohmann::json::array();
    for (std::size_t i = 0; i < eases.size() && i < 5; ++i)
        named.push_back({{"name", eases[i].name}, {"blender", eases[i].blender}, {"max_error", eases[i].max_error}});
    j["named_eases"] = named;
    j["cubic_bezier"] = {{"css", css_text(*bezier.bezier)}, {"max_error", bezier.max_error}};
    return j;
}

void print_summary(const CurveArgs& a, const DerivedCurve& d, const CurveFigures& fig, const CurveFit& fit,
                   const std::vector<EaseMatch>& eases, const EaseMatch& bezier) {
    fmt::print("take       {} ({})\n", d.name, d.derivation["source"].get<std::string>());
    if (d.segment)
        fmt::print("segment    frames {}..{} ({} frames), rest offset {:.3f} px/frame{}\n", d.segment->ts,
                   d.segment->te, d.segment->frames(), d.offset_px_per_frame,
                   d.derivation["recomputed"].get<bool>() ? " (recomputed)" : " (as stored)");
    fmt::print("smoothing  {}\n", d.derivation["smoothing"].get<std::string>());
    if (d.source_frames != static_cast<int>(d.p.size()))
        fmt::print("retimed    {} -> {} frames ({})\n", d.source_frames, d.p.size(),
                   d.derivation["retime"].get<std::string>());
    fmt::print("curve      {} frames at {:g} fps ({:.3f} s), {}; peak p({}) = {:.4f}; mass centre {:.2f}; "
               "half done at {:.2f}\n",
               fig.frames, d.fps, fig.frames / d.fps, fig.shape, fig.peak_frame, fig.peak, fig.centroid,
               fig.half_time);
    fmt::print("fit        {} keys {} tolerance {:g} of the move (max error {:.2g}, rms {:.2g})\n",
               fit.keys.size(), fit.within_tolerance ? "within" : "NOT within", fit.tolerance, fit.max_error,
               fit.rms_error);
    for (int i = 0; i < a.eases && i < static_cast<int>(eases.size()); ++i) {
        const EaseMatch& m = eases[static_cast<std::size_t>(i)];
        fmt::print("{}{}{} max error {:.3f}{}\n", i == 0 ? "eases      " : "           ", m.name,
                   m.blender.empty() ? "" : " (Blender " + m.blender + ")", m.max_error,
                   m.bezier ? ", " + css_text(*m.bezier) : "");
    }
    fmt::print("bezier     {} max error {:.3f} ({} one-segment fit within {:g})\n", css_text(*bezier.bezier),
               bezier.max_error, bezier.max_error <= a.ease_tolerance ? "a" : "no", a.ease_tolerance);
}

int run_curve(const CurveArgs& a) {
    // --json owns standard output: a file written there too would make it unreadable.
    for (const auto& [option, file] : {std::pair{"--json-out", &a.json_out}, std::pair{"--csv-out", &a.csv_out}})
        if (a.json && *file == "-")
            return report_error("curve", std::string("--json prints on standard output, which ") + option +
                                             " - already fills; give " + option + " FILE",
                                kExitUsage);
    auto d = load_and_derive("curve", a.take, a.library, a.choices);
    if (!d) return kExitUsage;
    const CurveFigures fig = describe_curve(d->p);
    const std::vector<double> cum = cumulative(d->p);
    const CurveFit fit = fit_keys(cum, a.tolerance);
    const std::vector<EaseMatch> eases = match_named_eases(cum);
    const EaseMatch bezier = fit_cubic_bezier(cum);
    const std::string document = curve_document(*d, fig, fit, eases, bezier).dump(1) + "\n";
    if (a.json) {
        if (auto st = write_output("-", document); !st) return report_error("curve", st.error().message);
    } else {
        print_summary(a, *d, fig, fit, eases, bezier);
    }
    if (!a.json_out.empty())
        if (auto st = write_output(a.json_out, document); !st) return report_error("curve", st.error().message);
    if (!a.csv_out.empty())
        if (auto st = write_output(a.csv_out, curve_csv(d->p)); !st) return report_error("curve", st.error().message);
    return kExitOk;
}

}  // namespace

void register_curve(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<CurveArgs>();
    CLI::App* cmd = app.add_subcommand("curve", "Derive a take's timing curve with the designer's choices and "
                                                "summarise it (fit, named eases)");
    cmd->add_option("TAKE", args->take, kTakeArgumentHelp)->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    add_curve_options(*cmd, args->choices);
    cmd->add_flag("--json", args->json,
                  "Print the curve JSON (what --json-out writes) on stdout instead of the summary");
    cmd->add_option("--json-out", args->json_out, "Write the curve as JSON (usable as a TAKE later)")
        ->check(non_empty_name("--json-out file"));
    cmd->add_option("--csv-out", args->csv_out, "Write the curve as CSV: i, p, P")->check(non_empty_name("--csv-out file"));
    cmd->add_option("--tolerance", args->tolerance, "Fit tolerance, fraction of the move")
        ->check(positive_number())
        ->capture_default_str();
    cmd->add_option("--ease-tolerance", args->ease_tolerance,
                    "Max error (fraction of the move) for the one-segment cubic-bezier to count as a fit")
        ->check(positive_number())
        ->capture_default_str();
    cmd->add_option("--eases", args->eases, "How many named eases to list")
        ->check(non_negative_number())
        ->capture_default_str();
    cmd->callback([args, &result] { result.exit_code = run_curve(*args); });
}

}  // namespace easecam::host
