// easecam_kil_check: the host half of the kernel-in-the-loop tier. It judges the take that came
// out of the guest (pulled over USB CDC-ACM by `easecam pull --frames`) against the recording
// that was fed through vivid's loopback, and prints "RESULT PASS|FAIL <what>" lines (the
// tier's contract, as the guest's). Exit code: the number of failed checks.
//
//  1. the device's analysis is the offline one: analysis.json without its "take" metadata
//     equals `easecam extract --json` on the take's own frames.y4m, key for key (tolerance
//     zero: the same integer code on the same bytes);
//  2. the loopback is faithful: every stored frame is byte-for-byte a frame of the recording,
//     in order, from the first to the last, with at most --max-skips frames never captured
//     (frames held at the ends and repeated frames are counted and reported);
//  3. the curve is the recording's: `easecam compare --json` of the take against
//     `easecam extract --json` on the recording has r >= --min-r.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "easecam/common/y4m.h"

namespace {

int failures = 0;

void result(bool ok, const std::string& what) {
    std::printf("RESULT %s %s\n", ok ? "PASS" : "FAIL", what.c_str());
    if (!ok) ++failures;
}

bool read_json(const std::string& path, nlohmann::json& out) {
    std::ifstream in(path);
    if (!in) {
        result(false, "cannot open " + path);
        return false;
    }
    try {
        out = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        result(false, path + ": " + e.what());
        return false;
    }
    return true;
}

bool read_frames(const std::string& path, std::vector<std::string>& frames, int& width, int& height) {
    auto reader = easecam::media::Y4mReader::open(path);
    if (!reader) {
        result(false, reader.error().message);
        return false;
    }
    width = reader->info().width;
    height = reader->info().height;
    std::vector<uint8_t> luma(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    for (;;) {
        auto got = reader->read_frame(luma);
        if (!got) {
            result(false, got.error().message);
            return false;
        }
        if (!got.value()) return true;
        frames.emplace_back(luma.begin(), luma.end());
    }
}

void check_same_analysis(const nlohmann::json& device_doc, const nlohmann::json& offline) {
    nlohmann::json device = device_doc;
    device.erase("take");
    std::string differing;
    for (const auto& [key, value] : offline.items())
        if (!device.contains(key) || device[key] != value) differing += " " + key;
    for (const auto& [key, value] : device.items())
        if (!offline.contains(key)) differing += " " + key;
    result(differing.empty(), "device analysis == easecam extract on the take's frames" +
                                  (differing.empty() ? std::string(" (every key, bit-identical)")
                                                     : ": differs in" + differing));
}

void check_frames(const std::string& take_frames, const std::string& recording, int max_skips) {
    std::vector<std::string> stored, source;
    int w = 0, h = 0, sw = 0, sh = 0;
    if (!read_frames(take_frames, stored, w, h) || !read_frames(recording, source, sw, sh)) return;
    if (w != sw || h != sh) {
        result(false, "take frames are " + std::to_string(w) + "x" + std::to_string(h) + ", the recording " +
                          std::to_string(sw) + "x" + std::to_string(sh));
        return;
    }
    std::map<std::string, int> index;  // a frame's bytes -> its first index in the recording
    for (int i = static_cast<int>(source.size()) - 1; i >= 0; --i) index[source[static_cast<std::size_t>(i)]] = i;
    std::vector<int> got;  // the recording frame each stored frame is
    int unknown = 0;
    for (const std::string& f : stored) {
        auto it = index.find(f);
        if (it == index.end()) ++unknown;
        else got.push_back(it->second);
    }
    int backwards = 0, repeats = 0, skips = 0;
    std::string runs;  // "0x6 1-84 84x9": runs of consecutive frames, and frames held (x count)
    for (std::size_t i = 0; i < got.size();) {
        std::size_t j = i;
        if (i + 1 < got.size() && got[i + 1] == got[i]) {
            while (j + 1 < got.size() && got[j + 1] == got[i]) ++j;
            runs += " " + std::to_string(got[i]) + "x" + std::to_string(j - i + 1);
            repeats += static_cast<int>(j - i);
        } else {
            while (j + 1 < got.size() && got[j + 1] == got[j] + 1 && !(j + 2 < got.size() && got[j + 2] == got[j + 1])) ++j;
            runs += " " + std::to_string(got[i]) + (j > i ? "-" + std::to_string(got[j]) : "");
        }
        if (j + 1 < got.size()) {
            if (got[j + 1] < got[j]) ++backwards;
            else skips += got[j + 1] - got[j] - 1;
        }
        i = j + 1;
    }
    const int first = got.empty() ? -1 : got.front(), last = got.empty() ? -1 : got.back();
    const int n = static_cast<int>(source.size());
    std::printf("loopback: %zu stored frames = recording frames%s (%d repeated, %d never captured, %d unknown)\n",
                stored.size(), runs.c_str(), repeats, skips, unknown);
    result(unknown == 0, "every stored frame is byte-exact a recorded frame (" + std::to_string(unknown) + " others)");
    result(backwards == 0 && first == 0 && last == n - 1,
           "stored frames run through the recording in order, frame 0 to " + std::to_string(n - 1));
    result(skips <= max_skips, "recorded frames never captured: " + std::to_string(skips) + " (at most " +
                                   std::to_string(max_skips) + ")");
}

void check_compare(const nlohmann::json& compare, double min_r) {
    const double r = compare.value("r", -2.0);
    char line[200];
    std::snprintf(line, sizeof line, "take's timing curve vs the recording's offline curve: r = %.5f over %d frames (at least %.3f)",
                  r, compare.value("frames_compared", 0), min_r);
    result(r >= min_r, line);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Host-side checks of the kernel-in-the-loop tier's pulled take (tests/kernel/run-kil.sh)"};
    std::string take, offline, recording, compare;
    double min_r = 0.99;
    int max_skips = 0;
    app.add_option("--take", take, "The pulled take folder (analysis.json, frames.y4m)")->required();
    app.add_option("--offline", offline, "easecam extract --json of the take's frames.y4m")->required();
    app.add_option("--recording", recording, "The Y4M recording fed through the loopback")->required();
    app.add_option("--compare", compare, "easecam compare --json of the take against the recording's extract")->required();
    app.add_option("--min-r", min_r, "Least correlation r with the recording's curve");
    app.add_option("--max-skips", max_skips, "Most recorded frames the camera may miss");
    CLI11_PARSE(app, argc, argv);

    nlohmann::json device, off, cmp;
    if (read_json(take + "/analysis.json", device) && read_json(offline, off)) check_same_analysis(device, off);
    check_frames(take + "/frames.y4m", recording, max_skips);
    if (read_json(compare, cmp)) check_compare(cmp, min_r);
    return failures;
}
