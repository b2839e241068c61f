// easecam rm: deletes takes on the appliance, only once the library holds them (or --force);
// with --local, the library's copies instead.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "easecam/common/take_store.h"
#include "host_paths.h"
#include "library_edit.h"
#include "link_options.h"
#include "take_library.h"

namespace easecam::host {

namespace {

struct RmArgs {
    LinkOptions link;
    std::string library;
    bool force = false;
    bool local = false;
    std::vector<std::string> ids;
};

// rm --local: the library's own copies, through the store's removal (the web page's delete).
int remove_local(const RmArgs& args, const std::vector<uint32_t>& ids) {
    const std::string library = library_or_default(args.library);
    int failed = 0, usage = 0;
    for (uint32_t id : ids) {
        EditFailure why = EditFailure::none;
        if (Status s = remove_take(library, id, &why); !s) {
            (why == EditFailure::not_found ? usage : failed) += 1;
            report_error("rm", s.error().message);
            continue;
        }
        std::printf("deleted %s from the library %s\n", store::take_dir_name(id).c_str(), library.c_str());
    }
    return failed ? kExitFailure : usage ? kExitUsage : kExitOk;
}

int run_rm(const RmArgs& args) {
    auto ids = parse_take_ids(args.ids);
    if (!ids) return report_error("rm", ids.error().message, kExitUsage);
    if (args.local && args.force) return report_error("rm", "--force is for the appliance's takes, not with --local", kExitUsage);
    if (args.local) return remove_local(args, *ids);
    auto c = connect_device(args.link, "rm");
    if (!c) return report_error("rm", c.error().message);
    std::optional<TakeLibrary> library;
    if (!args.force) {
        auto lib = TakeLibrary::open(library_or_default(args.library));
        if (!lib) return report_error("rm", lib.error().message);
        library.emplace(std::move(lib.value()));
    }
    int failed = 0;
    for (uint32_t id : *ids) {
        const std::string name = store::take_dir_name(id);
        if (library) {
            auto remote = c->client->take(id);
            if (!remote) {
                failed += report_error("rm", name + ": " + remote.error().message) != 0;
                continue;
            }
            // Everything the device has of the take, frames included, must be safe in the library.
            const LocalCheck local = library->check(*remote, true);
            if (local.state != LocalCheck::State::kComplete) {
                failed += report_error("rm", name + " is not complete in " + library->dir() + " (pull it with `easecam pull --frames " +
                                                 std::to_string(id) + "`), or use --force") != 0;
                continue;
            }
        }
        if (Status s = c->client->delete_take(id); !s) {
            failed += report_error("rm", name + ": " + s.error().message) != 0;
            continue;
        }
        std::printf("deleted %s from the appliance\n", name.c_str());
    }
    return failed ? kExitFailure : kExitOk;
}

}  // namespace

void register_rm(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<RmArgs>();
    CLI::App* cmd = app.add_subcommand("rm", "Delete takes on the appliance (only those already safe in the library)");
    add_link_options(*cmd, args->link);
    cmd->add_option("ID", args->ids, "Takes to delete (42 or take-000042)")->required();
    add_library_option(*cmd, args->library, "Library that must hold the takes (default: see docs/cli.md)", OldLibrarySpelling::dash_o);
    cmd->add_flag("-f,--force", args->force, "Delete even takes the library does not hold");
    cmd->add_flag("--local", args->local,
                  "Delete the takes from the library instead (the appliance is not asked; what it still holds stays)");
    cmd->callback([args, &result] { result.exit_code = run_rm(*args); });
}

}  // namespace easecam::host
