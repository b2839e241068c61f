// easecam config get [KEY] / config set KEY VALUE: the appliance's configuration.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "link_options.h"

namespace easecam::host {

namespace {

struct ConfigArgs {
    LinkOptions link;
    std::string key;
    std::string value;
    bool json = false;
};

int run_get(const ConfigArgs& args) {
    auto c = connect_device(args.link, "config");
    if (!c) return report_error("config", c.error().message);
    auto items = c->client->config();
    if (!items) return report_error("config", c->port + ": " + items.error().message);
    if (!args.key.empty()) {
        for (const auto& item : *items)
            if (item.key == args.key) {
                std::printf("%s\n", item.value.c_str());
                return kExitOk;
            }
        return report_error("config", "no configuration key '" + args.key + "' on the appliance", kExitUsage);
    }
    if (args.json) {
        nlohmann::json j = nlohmann::json::object();
        for (const auto& item : *items) j[item.key] = item.value;
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    for (const auto& item : *items) std::printf("%-24s %-12s %s\n", item.key.c_str(), item.value.c_str(), item.help.c_str());
    return kExitOk;
}

int run_set(const ConfigArgs& args) {
    auto c = connect_device(args.link, "config");
    if (!c) return report_error("config", c.error().message);
    auto r = c->client->set_config(args.key, args.value);
    if (!r) {
        const auto code = c->client->last_error_code();
        const bool usage = code == protocol::ErrorCode::kNotFound || code == protocol::ErrorCode::kBadValue;
        return report_error("config", args.key + ": " + r.error().message, usage ? kExitUsage : kExitFailure);
    }
    std::printf("%s = %s\n", r->key.c_str(), r->value.c_str());
    return kExitOk;
}

}  // namespace

void register_config(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ConfigArgs>();
    CLI::App* cmd = app.add_subcommand("config", "Read or change the appliance's configuration");
    cmd->require_subcommand(1);
    CLI::App* get = cmd->add_subcommand("get", "Print every key (or one key's value)");
    add_link_options(*get, args->link);
    get->add_option("key", args->key, "Only this key's value");
    get->add_flag("--json", args->json, "Print one JSON object of key: value");
    get->callback([args, &result] { result.exit_code = run_get(*args); });
    CLI::App* set = cmd->add_subcommand("set", "Change one key (the appliance checks the value)");
    add_link_options(*set, args->link);
    set->add_option("key", args->key, "Configuration key (see `easecam config get`)")->required();
    set->add_option("value", args->value, "New value")->required();
    set->callback([args, &result] { result.exit_code = run_set(*args); });
}

}  // namespace easecam::host
