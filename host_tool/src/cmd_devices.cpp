// easecam devices: the appliances attached, each identified by asking it (HELLO).
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "link_options.h"

namespace easecam::host {

namespace {

struct DevicesArgs {
    bool json = false;
    bool all = false;
    int timeout_ms = 300;
    bool verbose = false;
};

int run_devices(const DevicesArgs& args) {
    const auto probes = probe_ports(args.timeout_ms, args.verbose);
    int found = 0;
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : probes) {
        if (p.hello) ++found;
        if (!p.hello && !args.all) continue;
        if (args.json) {
            nlohmann::json j = {{"port", p.port.path}, {"device", p.port.real_path}};
            if (p.hello) {
                j["serial"] = p.hello->serial;
                j["model"] = p.hello->model;
                j["firmware"] = p.hello->firmware_version;
                j["protocol"] = p.hello->version;
            } else {
                j["error"] = p.error;
            }
            if (p.port.usb_vid >= 0) {
                char id[16];
                std::snprintf(id, sizeof id, "%04x:%04x", p.port.usb_vid, p.port.usb_pid);
                j["usb"] = id;
            }
            out.push_back(j);
            continue;
        }
        if (p.hello)
            std::printf("%-40s %-12s %-14s firmware %s\n", p.port.path.c_str(), p.hello->serial.c_str(),
                        p.hello->model.c_str(), p.hello->firmware_version.c_str());
        else
            std::printf("%-40s not an easecam: %s\n", p.port.path.c_str(), p.error.c_str());
    }
    if (args.json) std::printf("%s\n", out.dump(2).c_str());
    if (found == 0) {
        return report_error("devices", "no easecam found (" + std::to_string(probes.size()) + " serial port" +
                                           (probes.size() == 1 ? "" : "s") + " asked)");
    }
    return kExitOk;
}

}  // namespace

void register_devices(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<DevicesArgs>();
    CLI::App* cmd = app.add_subcommand(
        "devices", "List the appliances attached (ttyACM ports, /dev/serial/by-id, /dev/easecam, $EASECAM_SCAN)");
    cmd->add_flag("--json", args->json, "Print a JSON array instead of the table");
    cmd->add_flag("-a,--all", args->all, "Also list the serial ports that are not an easecam, and why");
    cmd->add_option("--timeout", args->timeout_ms, "Milliseconds each port has to answer")->capture_default_str();
    cmd->add_flag("-v,--verbose", args->verbose, "Print what happens on each link on stderr");
    cmd->footer("Exit status: 0 when at least one appliance answered, 1 when none did.");
    cmd->callback([args, &result] { result.exit_code = run_devices(*args); });
}

}  // namespace easecam::host
