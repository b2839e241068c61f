// easecam list: the takes on the appliance, with a sparkline of each take's speed and whether
// the local library already holds it.
#include <cstdio>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/take_store.h"
#include "host_paths.h"
#include "link_options.h"
#include "take_library.h"
#include "sparkline.h"

namespace easecam::host {

namespace {

struct ListArgs {
    LinkOptions link;
    bool json = false;
    std::string library;
};

double q8(int32_t v) { return static_cast<double>(v) / algo::kOneQ8; }

std::string short_time(const std::string& utc) {
    // "2025-01-01T10:00:00.250Z" -> "2025-01-01 10:00:00"
    if (utc.size() < 19) return utc.empty() ? "-" : utc;
    std::string s = utc.substr(0, 19);
    s[10] = ' ';
    return s;
}

int run_list(const ListArgs& args) {
    auto c = connect_device(args.link, "list");
    if (!c) return report_error("list", c.error().message);
    auto rows = c->client->list_takes();
    if (!rows) return report_error("list", c->port + ": " + rows.error().message);
    // How many gestures each take holds is in its details (TAKE_META), not in the list's
    // summaries; a take deleted in between has none to show.
    std::vector<std::optional<uint32_t>> gestures;
    for (const auto& r : *rows) {
        auto details = c->client->take(r.id());
        if (details) {
            gestures.emplace_back(details->gesture_count);
        } else if (c->client->last_error_code() == protocol::ErrorCode::kNotFound) {
            gestures.emplace_back(std::nullopt);
        } else {
            return report_error("list", c->port + ": " + details.error().message);
        }
    }
    const std::string library = library_or_default(args.library);
    if (args.json) {
        nlohmann::json out = nlohmann::json::array();
        for (std::size_t i = 0; i < rows->size(); ++i) {
            const auto& r = (*rows)[i];
            const auto& s = r.summary;
            const LibraryState local = library_state(library, r);
            std::vector<int> spark(s.spark.begin(), s.spark.begin() + s.spark_count);
            out.push_back({{"id", s.id},
                           {"name", store::take_dir_name(s.id)},
                           {"time", r.time_utc.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.time_utc)},
                           {"duration_s", s.duration_ms / 1000.0},
                           {"frames", s.frames},
                           {"dropped_frames", s.dropped_frames},
                           {"fps", s.fps_den ? double(s.fps_num) / s.fps_den : 0.0},
                           {"width", s.width},
                           {"height", s.height},
                           {"rejected", r.rejected()},
                           {"frames_stored", (s.flags & protocol::kTakeFramesStored) != 0},
                           {"segment", (s.flags & protocol::kTakeSegmentFound)
                                           ? nlohmann::json{{"ts", s.segment_ts}, {"te", s.segment_te}}
                                           : nlohmann::json(nullptr)},
                           {"offset", q8(s.offset_q8)},
                           {"gestures", gestures[i] ? nlohmann::json(*gestures[i]) : nlohmann::json(nullptr)},
                           {"peak_speed", q8(s.peak_speed_q8)},
                           {"sparkline", spark},
                           {"pulled", local == LibraryState::kPulled},
                           {"library", library_state_name(local)}});
        }
        std::printf("%s\n", out.dump(2).c_str());
        return kExitOk;
    }
    if (rows->empty()) {
        std::printf("no takes on %s\n", c->port.c_str());
        return kExitOk;
    }
    std::printf("%-12s %-19s %7s %6s %5s %-9s %8s %6s  %-24s %s\n", "TAKE", "RECORDED (UTC)", "LENGTH", "FRAMES",
                "DROPS", "SEGMENT", "GESTURES", "PEAK", "SPEED", "NOTES");
    for (std::size_t i = 0; i < rows->size(); ++i) {
        const auto& r = (*rows)[i];
        const auto& s = r.summary;
        std::vector<double> spark(s.spark.begin(), s.spark.begin() + s.spark_count);
        char segment[24] = "-";
        if (s.flags & protocol::kTakeSegmentFound) std::snprintf(segment, sizeof segment, "%d..%d", s.segment_ts, s.segment_te);
        std::string notes;
        if (r.rejected()) notes += "rejected ";
        // "pulled" only when the library holds this very take complete; else what it holds.
        if (const LibraryState local = library_state(library, r); local != LibraryState::kAbsent)
            notes += std::string(library_state_name(local)) + " ";
        if (!(s.flags & protocol::kTakeFramesStored)) notes += "no-frames ";
        const std::string line = sparkline(spark, static_cast<int>(protocol::kSparkPoints));
        // the sparkline is UTF-8: pad by characters, not bytes
        const std::size_t pad = protocol::kSparkPoints > spark.size() ? protocol::kSparkPoints - spark.size() : 0;
        const std::string count = gestures[i] ? std::to_string(*gestures[i]) : "-";
        if (gestures[i] && *gestures[i] == 0) notes += "no-gesture ";
        std::printf("%-12s %-19s %6.2fs %6u %5u %-9s %8s %6.2f  %s%s %s\n", store::take_dir_name(s.id).c_str(),
                    short_time(r.time_utc).c_str(), s.duration_ms / 1000.0, s.frames, s.dropped_frames, segment,
                    count.c_str(), q8(s.peak_speed_q8), line.c_str(), std::string(pad, ' ').c_str(), notes.c_str());
    }
    return kExitOk;
}

}  // namespace

void register_list(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ListArgs>();
    CLI::App* cmd = app.add_subcommand("list", "List the takes on the appliance (with a sparkline of each take's speed)");
    add_link_options(*cmd, args->link);
    cmd->add_flag("--json", args->json, "Print a JSON array instead of the table (keys in docs/cli.md)");
    add_library_option(*cmd, args->library, "Library to compare with for the 'pulled' note (default: see docs/cli.md)", OldLibrarySpelling::dash_o);
    cmd->callback([args, &result] { result.exit_code = run_list(*args); });
}

}  // namespace easecam::host
