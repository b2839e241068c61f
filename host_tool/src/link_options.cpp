#include "link_options.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace easecam::host {

void add_link_options(CLI::App& cmd, LinkOptions& o) {
    cmd.add_option("-p,--port", o.port,
                   "Serial port of the appliance (default: $EASECAM_PORT, else the one appliance attached)");
    cmd.add_option("--timeout", o.timeout_ms, "Longest wait in ms for an answer before asking again (shorter once the round trip is known)")
        ->check(CLI::Range(20, 60000))
        ->capture_default_str();
    cmd.add_option("--retries", o.retries, "Times a request is repeated before giving up")
        ->check(CLI::Range(0, 100))
        ->capture_default_str();
    cmd.add_flag("-v,--verbose", o.verbose, "Print what happens on the link (retries, damaged frames) on stderr");
}

std::string human_bytes(uint64_t bytes) {
    char buf[32];
    if (bytes < 1000) std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
    else if (bytes < 1000 * 1000) std::snprintf(buf, sizeof buf, "%.1f kB", bytes / 1e3);
    else if (bytes < 1000ull * 1000 * 1000) std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
    else std::snprintf(buf, sizeof buf, "%.2f GB", bytes / 1e9);
    return buf;
}

Expected<std::vector<uint32_t>> parse_take_ids(const std::vector<std::string>& args) {
    std::vector<uint32_t> ids;
    for (const auto& a : args) {
        auto id = parse_take_id(a);
        if (!id) return make_error("'" + a + "' is not a take id (42 or take-000042)");
        // "2 2 take-000002" is take 2 once (pulling it twice failed on the second import).
        if (std::find(ids.begin(), ids.end(), *id) == ids.end()) ids.push_back(*id);
    }
    return ids;
}

namespace {

ClientOptions client_options(const LinkOptions& o, const std::string& port) {
    ClientOptions c;
    c.timeout_ms = o.timeout_ms;
    c.slow_timeout_ms = std::max(o.timeout_ms * 10, 5000);
    c.retries = o.retries;
    if (o.verbose) c.trace = [port](const std::string& line) { std::fprintf(stderr, "[%s] %s\n", port.c_str(), line.c_str()); };
    return c;
}

Expected<Connection> open_and_greet(const std::string& port, const LinkOptions& o) {
    auto link = open_serial(port);
    if (!link) return link.error();
    Connection c;
    c.port = port;
    c.link = std::move(link.value());
    c.client = std::make_unique<Client>(*c.link, client_options(o, port));
    auto h = c.client->hello();
    if (!h) return make_error(port + ": " + h.error().message);
    return c;
}

}  // namespace

std::vector<Probe> probe_ports(int timeout_ms, bool verbose) {
    std::vector<Probe> out;
    for (const PortFacts& p : candidate_ports()) {
        Probe probe;
        probe.port = p;
        LinkOptions o;
        o.timeout_ms = timeout_ms;
        o.retries = 1;
        o.verbose = verbose;
        auto c = open_and_greet(p.path, o);
        if (c) probe.hello = c->client->device();
        else probe.error = c.error().message;
        out.push_back(std::move(probe));
    }
    return out;
}

Expected<Connection> connect_device(const LinkOptions& o, const char*) {
    std::string port = o.port;
    if (port.empty())
        if (const char* env = std::getenv("EASECAM_PORT"); env && *env) port = env;
    if (!port.empty()) return open_and_greet(port, o);
    const auto probes = probe_ports(std::min(o.timeout_ms, 300), o.verbose);
    std::vector<const Probe*> found;
    for (const auto& p : probes)
        if (p.hello) found.push_back(&p);
    if (found.empty()) {
        // The one appliance may be there, held by another easecam: say so, not "none found".
        for (const auto& p : probes)
            if (p.error == port_busy_message(p.port.path)) return make_error(p.error);
        std::string looked;
        for (const auto& p : probes) looked += (looked.empty() ? "" : ", ") + p.port.path;
        return make_error("no easecam found (" +
                          (looked.empty() ? std::string("no serial ports") : "asked " + looked) +
                          "); connect it, or give --port PATH");
    }
    if (found.size() > 1) {
        std::string list;
        for (const auto* p : found) list += "\n  " + p->port.path + "  (" + p->hello->serial + ")";
        return make_error("several appliances attached; choose one with --port:" + list);
    }
    return open_and_greet(found[0]->port.path, o);
}

}  // namespace easecam::host
