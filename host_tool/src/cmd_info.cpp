// easecam info: the appliance's identity, state, storage, link counters and configuration.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "easecam/common/take_store.h"
#include "link_options.h"

namespace easecam::host {

namespace {

struct InfoArgs {
    LinkOptions link;
    bool json = false;
};

int run_info(const InfoArgs& args) {
    auto c = connect_device(args.link, "info");
    if (!c) return report_error("info", c.error().message);
    auto info = c->client->info();
    if (!info) return report_error("info", c->port + ": " + info.error().message);
    auto config = c->client->config();
    if (!config) return report_error("info", c->port + ": " + config.error().message);
    const auto& i = *info;
    if (args.json) {
        nlohmann::json j = {{"port", c->port},
                            {"serial", i.serial},
                            {"model", i.model},
                            {"firmware", i.firmware_version},
                            {"protocol", i.protocol_version},
                            {"state", protocol::device_state_name(i.state)},
                            {"active_take", i.active_take ? nlohmann::json(i.active_take) : nlohmann::json(nullptr)},
                            {"takes", i.take_count},
                            {"storage_used_bytes", i.storage_used_bytes},
                            {"storage_free_bytes", i.storage_free_bytes},
                            {"uptime_s", static_cast<double>(i.uptime_ms) / 1000.0},
                            {"link_frames_ok", i.link_frames_ok},
                            {"link_frames_bad", i.link_frames_bad}};
        nlohmann::json cfg = nlohmann::json::object();
        for (const auto& item : *config) cfg[item.key] = item.value;
        j["config"] = cfg;
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    std::printf("port:      %s (%s)\n", c->port.c_str(), c->link->backend());
    std::printf("appliance: %s, serial %s, firmware %s, protocol %u\n", i.model.c_str(), i.serial.c_str(),
                i.firmware_version.c_str(), unsigned(i.protocol_version));
    std::printf("state:     %s", protocol::device_state_name(i.state));
    if (i.active_take) std::printf(" (%s)", store::take_dir_name(i.active_take).c_str());
    std::printf("\ntakes:     %u\n", i.take_count);
    std::printf("storage:   %s used, %s free\n", human_bytes(i.storage_used_bytes).c_str(),
                human_bytes(i.storage_free_bytes).c_str());
    std::printf("uptime:    %.0f s\n", static_cast<double>(i.uptime_ms) / 1000.0);
    std::printf("link:      %u frames received intact, %u damaged\n", i.link_frames_ok, i.link_frames_bad);
    std::printf("configuration:\n");
    for (const auto& item : *config)
        std::printf("  %-24s %-12s %s\n", item.key.c_str(), item.value.c_str(), item.help.c_str());
    return kExitOk;
}

}  // namespace

void register_info(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Show the appliance: identity, state, storage, configuration");
    add_link_options(*cmd, args->link);
    cmd->add_flag("--json", args->json, "Print one JSON object instead of the text");
    cmd->callback([args, &result] { result.exit_code = run_info(*args); });
}

}  // namespace easecam::host
