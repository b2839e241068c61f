// `easecam compare A B`: the paper's correlation r between two timing curves (A judged against
// the reference B, e.g. a curve keyed by hand), with its zero-padding alignment rules.
#include <fmt/format.h>

#include "commands.h"
#include "curve_compare.h"
#include "curve_options.h"
#include "host_io.h"
#include "host_paths.h"

namespace easecam::host {

namespace {

struct CompareArgs {
    std::string a, b;
    std::string library;  // where take ids are looked up (-L)
    CurveChoices choices;
    std::string align = "auto";
    bool json = false;
};

int run_compare(const CompareArgs& args) {
    auto how = parse_alignment(args.align);
    if (!how) {
        report_error("compare", how.error().message);
        return kExitUsage;
    }
    auto a = load_and_derive("compare", args.a, args.library, args.choices);
    if (!a) return kExitUsage;
    auto ref = load_take(args.b, args.library);
    if (!ref) {
        report_error("compare", ref.error().message);
        return kExitUsage;
    }
    if (ref->timing.empty()) {
        report_error("compare", args.b + ": holds no timing curve");
        return kExitUsage;
    }
    auto c = compare_curves(a->p, ref->timing, *how);
    if (!c) {
        report_error("compare", c.error().message);
        return kExitFailure;
    }
    if (args.json) {
        const nlohmann::json j{{"r", c->r},
                               {"alignment", to_string(c->alignment)},
                               {"why", c->why},
                               {"frames_a", c->frames_a},
                               {"frames_b", c->frames_b},
                               {"frames_compared", c->frames_compared},
                               {"a", a->name},
                               {"b", ref->name}};
        fmt::print("{}\n", j.dump(1));
    } else {
        fmt::print("r = {:.4f}  ({} {} frames vs reference {} {} frames; aligned at the {}, {}; compared over {} "
                   "frames)\n",
                   c->r, a->name, c->frames_a, ref->name, c->frames_b, to_string(c->alignment), c->why,
                   c->frames_compared);
        fmt::print("paper's scale: 0.80 was rejected by the designer, 0.92 accepted; mean of first-time users 0.90\n");
    }
    return kExitOk;
}

}  // namespace

void register_compare(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand("compare", "Correlation r between a take's timing curve and a reference "
                                                  "curve (the paper's judgement)");
    cmd->add_option("A", args->a, "The take (or curve) to judge; the curve options apply to it")->required();
    cmd->add_option("B", args->b, "The reference curve: take (or take id), curve JSON or CSV with a p column")->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_option("--align", args->align,
                    "auto (start for an ease-out reference, end for an ease-in one), start, end (zero padding as "
                    "in the paper) or resample (A retimed to B's length)")
        ->capture_default_str();
    cmd->add_flag("--json", args->json, "Print the result as JSON");
    add_curve_options(*cmd, args->choices);
    cmd->callback([args, &result] { result.exit_code = run_compare(*args); });
}

}  // namespace easecam::host
