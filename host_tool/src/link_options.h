// What every command that talks to the appliance shares: --port (or $EASECAM_PORT, or the one
// appliance attached), --timeout, --retries, --verbose; finding appliances; connecting; and
// reporting errors through host_io.h's report_error ("easecam <cmd>: <message>").
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "easecam/common/expected.h"
#include "host_io.h"
#include "link_client.h"
#include "serial_port.h"

namespace easecam::host {

struct LinkOptions {
    std::string port;      // empty: $EASECAM_PORT, else auto-detect
    int timeout_ms = 500;
    int retries = 6;
    bool verbose = false;
};

void add_link_options(CLI::App& cmd, LinkOptions& options);

struct Connection {
    std::unique_ptr<ByteLink> link;
    std::unique_ptr<Client> client;
    std::string port;
};

// Opens the port and says HELLO. Without --port and $EASECAM_PORT, asks every candidate port
// and takes the one appliance that answers (an error lists them when there are several).
Expected<Connection> connect_device(const LinkOptions& options, const char* command);

struct Probe {
    PortFacts port;
    std::optional<DeviceHello> hello;  // set when an easecam answered
    std::string error;                 // why not
};
// Asks each candidate port (serial_port.h) for HELLO, briefly.
std::vector<Probe> probe_ports(int timeout_ms, bool verbose);

// "5.0 kB", "1.2 MB" (powers of 1000, as disks are sold).
std::string human_bytes(uint64_t bytes);
// Take ids on the command line: "42" or "take-000042", each once in the order first given; an
// error names the bad one.
Expected<std::vector<uint32_t>> parse_take_ids(const std::vector<std::string>& args);

}  // namespace easecam::host
