// easecam pull: copies takes from the appliance into the local library (new ones by default),
// resuming broken transfers and pulling damaged local copies again.
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "commands.h"
#include "host_paths.h"
#include "link_options.h"
#include "progress.h"
#include "take_library.h"

namespace easecam::host {

namespace {

struct PullArgs {
    LinkOptions link;
    std::string library;
    bool all = false;
    bool frames = false;
    bool quiet = false;
    std::vector<std::string> ids;
};

int run_pull(const PullArgs& args) {
    auto ids = parse_take_ids(args.ids);
    if (!ids) return report_error("pull", ids.error().message, kExitUsage);
    const std::string dir = library_or_default(args.library);
    auto library = TakeLibrary::open(dir);
    if (!library) return report_error("pull", library.error().message);
    auto c = connect_device(args.link, "pull");
    if (!c) return report_error("pull", c.error().message);

    ProgressBar bar(!args.quiet && ::isatty(STDERR_FILENO));
    PullOptions o;
    o.frames = args.frames;
    o.include_rejected = args.all;
    o.ids = *ids;
    o.progress = [&](const PullProgress& p) { bar.update(p); };
    o.note = [&](const std::string& line) {
        if (!args.quiet) bar.note(line);
    };
    auto report = library->pull(*c->client, o);
    bar.clear();
    if (!report) {
        report_error("pull", report.error().message);
        return report_error("pull", "what arrived is kept; run the same command again to resume");
    }
    const auto& r = *report;
    if (!args.quiet) {
        std::printf("%zu pulled, %zu repaired, %zu already in %s", r.pulled.size(), r.repaired.size(),
                    r.up_to_date.size(), dir.c_str());
        if (!r.skipped_rejected.empty()) std::printf(", %zu rejected not pulled (--all pulls them)", r.skipped_rejected.size());
        std::printf(" (%s fetched)\n", human_bytes(r.bytes).c_str());
    }
    if (args.link.verbose) {
        const auto& k = c->client->counters();
        std::fprintf(stderr, "%s%u requests, %u repeated, %u timeouts, %u damaged frames, %u stale answers\n",
                     message_prefix("pull").c_str(), k.requests, k.resends, k.timeouts, k.bad_frames, k.stale);
    }
    return kExitOk;
}

}  // namespace

void register_pull(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<PullArgs>();
    CLI::App* cmd = app.add_subcommand("pull", "Copy new takes from the appliance into the local library");
    add_link_options(*cmd, args->link);
    add_library_option(*cmd, args->library, "Library folder (default: $EASECAM_LIBRARY, else ~/.local/share/easecam/takes)", OldLibrarySpelling::dash_o);
    cmd->add_flag("--all", args->all, "Also pull the takes the designer rejected");
    cmd->add_flag("--frames", args->frames, "Also pull each take's recorded frames (frames.y4m)");
    cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
    auto* ids = cmd->add_option("ID", args->ids, "Only these takes (42 or take-000042)");
    cmd->get_option("--all")->excludes(ids);
    cmd->footer("Without ID, pulls every take not yet complete in the library (damaged copies too).\n"
                "A broken transfer keeps what arrived; running the command again resumes it.");
    cmd->callback([args, &result] { result.exit_code = run_pull(*args); });
}

}  // namespace easecam::host
