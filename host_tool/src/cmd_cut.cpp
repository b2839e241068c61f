// `easecam cut TAKE --ts N --te N`: re-cuts a stored take, its timing curve recomputed for the
// segment given and written into its analysis.json (the web page's drag does the same).
#include <fmt/format.h>

#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "host_io.h"
#include "host_paths.h"
#include "library_edit.h"

namespace easecam::host {

namespace {

struct CutArgs {
    std::string take;
    std::string library;
    int ts = 0, te = 0;
    bool json = false;
};

std::string span_text(const std::optional<FrameSpan>& s) {
    return s ? fmt::format("{}..{}", s->ts, s->te) : std::string("none");
}

int run_cut(const CutArgs& a) {
    auto where = locate_store_take(a.take, a.library);
    if (!where) return report_error("cut", where.error().message, kExitUsage);
    EditFailure why = EditFailure::none;
    auto cut = cut_take(where->root, where->id, FrameSpan{a.ts, a.te}, &why);
    // A segment that does not fit the take is bad input; a store that cannot be written is not.
    if (!cut) return report_error("cut", cut.error().message, why == EditFailure::bad_input ? kExitUsage : kExitFailure);
    const std::string name = store::take_dir_name(where->id);
    if (a.json) {
        const auto span = [](const std::optional<FrameSpan>& s) {
            return s ? nlohmann::json{{"ts", s->ts}, {"te", s->te}} : nlohmann::json(nullptr);
        };
        fmt::print("{}\n", nlohmann::json{{"take", name}, {"store", where->root}, {"before", span(cut->before)},
                                          {"segment", span(cut->after)}, {"offset", cut->offset_px_per_frame},
                                          {"timing", cut->timing}}
                               .dump(1));
    } else {
        fmt::print("{}: segment {} -> {} ({} frames), rest offset {:.3f} px/frame; analysis.json rewritten\n", name,
                   span_text(cut->before), span_text(cut->after), cut->after.frames(), cut->offset_px_per_frame);
    }
    return kExitOk;
}

}  // namespace

void register_cut(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<CutArgs>();
    CLI::App* cmd = app.add_subcommand("cut", "Re-cut a stored take: set its segment and rewrite its timing curve");
    cmd->add_option("TAKE", args->take, "A take id in the library (take-000001 or 1), or a folder STORE/takes/take-N")
        ->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_option("--ts", args->ts, "First frame of the move (video frames from 0)")->required();
    cmd->add_option("--te", args->te, "Last frame of the move (te > ts, at most the take's frame count)")->required();
    cmd->add_flag("--json", args->json, "Print take, store, before, segment, offset and timing as JSON");
    cmd->callback([args, &result] { result.exit_code = run_cut(*args); });
}

}  // namespace easecam::host
