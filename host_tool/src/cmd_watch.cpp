// easecam watch: a live speed meter while the designer gestures (LIVE notifications).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/take_store.h"
#include "link_options.h"

namespace easecam::host {

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct WatchArgs {
    LinkOptions link;
    double seconds = 0;    // 0: until Ctrl-C
    int count = 0;         // 0: no limit
    double full_scale = 8; // px/frame at the right end of the meter
    bool json = false;     // one JSON object a line
};

std::string meter(double speed, double full_scale, int width) {
    const int fill = std::clamp(static_cast<int>(speed / full_scale * width + 0.5), 0, width);
    std::string s;
    for (int i = 0; i < width; ++i) s += i < fill ? "\u2588" : "\u00b7";
    return s;
}

std::string fixed(double v, int decimals) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// One update: a redrawn line on a terminal, else a line of words (or of JSON) per update.
void print_event(const LiveEvent& ev, const WatchArgs& args, bool redraw, double t_s) {
    const bool defined = ev.speed_q8 != protocol::kUndefinedSpeed;
    const double speed = defined ? static_cast<double>(ev.speed_q8) / algo::kOneQ8 : 0.0;
    const double mx = static_cast<double>(ev.marker_x_q8) / algo::kOneQ8;
    const double my = static_cast<double>(ev.marker_y_q8) / algo::kOneQ8;
    const bool marker = ev.has_marker();
    const bool reliability = ev.version >= 2 && defined;
    const double reliable = ev.reliable_permille / 1000.0;
    const std::string take = ev.take_id ? store::take_dir_name(ev.take_id) : "-";
    const char* state = protocol::device_state_name(ev.state);
    if (args.json) {
        nlohmann::json j = {{"t_s", std::round(t_s * 1000) / 1000}, {"seq", ev.seq}, {"state", state}, {"frame", ev.frame}};
        j["take"] = ev.take_id ? nlohmann::json(ev.take_id) : nlohmann::json(nullptr);
        j["speed"] = defined ? nlohmann::json(speed) : nlohmann::json(nullptr);
        j["marker"] = marker ? nlohmann::json{{"x", mx}, {"y", my}} : nlohmann::json(nullptr);
        j["reliable"] = reliability ? nlohmann::json(reliable) : nlohmann::json(nullptr);
        std::printf("%s\n", j.dump().c_str());
    } else if (redraw) {
        const std::string where = marker ? "marker " + fixed(mx, 1) + "," + fixed(my, 1) : std::string("marker -");
        const std::string trust = reliability ? fixed(reliable * 100, 0) + "% reliable" : std::string();
        std::printf("\r%-9s %-12s frame %5u  %6s px/frame  %s  %-20s %s\033[K", state, take.c_str(), ev.frame,
                    defined ? fixed(speed, 2).c_str() : "-", meter(speed, args.full_scale, 30).c_str(), where.c_str(),
                    trust.c_str());
    } else {
        std::printf("%s %s frame %u speed %s marker %s reliable %s\n", state, take.c_str(), ev.frame,
                    defined ? std::to_string(speed).c_str() : "null",
                    marker ? (fixed(mx, 2) + "," + fixed(my, 2)).c_str() : "null",
                    reliability ? fixed(reliable, 3).c_str() : "null");
    }
    std::fflush(stdout);
}

int run_watch(const WatchArgs& args) {
    auto c = connect_device(args.link, "watch");
    if (!c) return report_error("watch", c.error().message);
    constexpr uint16_t kLeaseMs = 3000;
    if (auto s = c->client->subscribe(kLeaseMs); !s) return report_error("watch", c->port + ": " + s.error().message);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
    const bool tty = ::isatty(STDOUT_FILENO);
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    auto renewed = start;
    int shown = 0;
    uint32_t expected_seq = 0;
    uint32_t missed = 0;
    bool first = true;
    while (!g_stop) {
        const auto now = clock::now();
        if (args.seconds > 0 && std::chrono::duration<double>(now - start).count() >= args.seconds) break;
        if (args.count > 0 && shown >= args.count) break;
        if (now - renewed > std::chrono::milliseconds(1000)) {  // keep the lease alive
            if (auto s = c->client->subscribe(kLeaseMs); !s) return report_error("watch", c->port + ": " + s.error().message);
            renewed = now;
        }
        auto e = c->client->next_live(200);
        if (!e) return report_error("watch", e.error().message);
        if (!e->has_value()) continue;
        const LiveEvent& ev = **e;
        if (!first && ev.seq != expected_seq) missed += ev.seq - expected_seq;
        first = false;
        expected_seq = ev.seq + 1;
        ++shown;
        print_event(ev, args, tty && !args.json, std::chrono::duration<double>(clock::now() - start).count());
    }
    if (tty && !args.json) std::printf("\n");
    (void)c->client->subscribe(0);  // stop LIVE at once rather than at the end of the lease
    if (missed) report_error("watch", std::to_string(missed) + " live updates were lost on the link");
    return kExitOk;
}

}  // namespace

void register_watch(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<WatchArgs>();
    CLI::App* cmd = app.add_subcommand("watch", "Live speed meter while the designer gestures (Ctrl-C to stop)");
    add_link_options(*cmd, args->link);
    cmd->add_option("--seconds", args->seconds, "Stop after this many seconds");
    cmd->add_option("--count", args->count, "Stop after this many updates");
    cmd->add_option("--full-scale", args->full_scale, "Speed (px/frame) at the right end of the meter")->capture_default_str();
    cmd->add_flag("--json", args->json,
                  "One JSON object a line: t_s, seq, state, take, frame, speed, marker ({x, y} or null), reliable");
    cmd->footer("On a terminal one line is redrawn; piped, one line per update:\n"
                "STATE TAKE frame N speed V marker X,Y reliable R (null where unknown).");
    cmd->callback([args, &result] { result.exit_code = run_watch(*args); });
}

}  // namespace easecam::host
