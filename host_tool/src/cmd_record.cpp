// easecam record start|stop: the host's way to press the take button.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "easecam/common/take_store.h"
#include "link_options.h"

namespace easecam::host {

namespace {

struct RecordArgs {
    LinkOptions link;
    std::string action;
};

int run_record(const RecordArgs& args) {
    auto c = connect_device(args.link, "record");
    if (!c) return report_error("record", c.error().message);
    const bool start = args.action == "start";
    auto r = c->client->record(start ? protocol::RecordAction::kStart : protocol::RecordAction::kStop);
    if (!r) return report_error("record", c->port + ": " + r.error().message);
    const auto [take, state] = *r;
    if (start)
        std::printf("recording %s\n", store::take_dir_name(take).c_str());
    else
        std::printf("stopped %s (%s)\n", store::take_dir_name(take).c_str(), protocol::device_state_name(state));
    return kExitOk;
}

}  // namespace

void register_record(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<RecordArgs>();
    CLI::App* cmd = app.add_subcommand("record", "Start or stop a take on the appliance (like its button)");
    add_link_options(*cmd, args->link);
    cmd->add_option("action", args->action, "start or stop")->required()->check(CLI::IsMember({"start", "stop"}));
    cmd->callback([args, &result] { result.exit_code = run_record(*args); });
}

}  // namespace easecam::host
