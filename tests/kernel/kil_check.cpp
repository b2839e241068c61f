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
//     `easecam extract --json` on the recording has r >= --min-r, when no frame of the move
//     reached the camera twice (else the figure is printed, not judged: see check_compare).
#include <cstdio>
#include <cstring>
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

// Returns how many frames of the recording within [move_lo, move_hi] the camera delivered more
// than once (-1 when the frames could not be compared).
int check_frames(const std::string& take_frames, const std::string& recording, int max_skips, int move_lo, int move_hi) {
    std::vector<std::string> stored, source;
    int w = 0, h = 0, sw = 0, sh = 0;
    if (!read_frames(take_frames, stored, w, h) || !read_frames(recording, source, sw, sh)) return -1;
    if (w != sw || h != sh) {
        result(false, "take frames are " + std::to_string(w) + "x" + std::to_string(h) + ", the recording " +
                          std::to_string(sw) + "x" + std::to_string(sh));
        return -1;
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
    int backwards = 0, repeats = 0, skips = 0, repeats_in_move = 0;
    std::string runs;  // "0x6 1-84 84x9": runs of consecutive frames, and frames held (x count)
    for (std::size_t i = 0; i < got.size();) {
        std::size_t j = i;
        if (i + 1 < got.size() && got[i + 1] == got[i]) {
            while (j + 1 < got.size() && got[j + 1] == got[i]) ++j;
            runs += " " + std::to_string(got[i]) + "x" + std::to_string(j - i + 1);
            repeats += static_cast<int>(j - i);
            if (got[i] >= move_lo && got[i] <= move_hi) ++repeats_in_move;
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
    return repeats_in_move;
}

// A frame shown twice inside the move is a frame of no motion in the take: the take's curve is
// then rightly not the recording's (one such frame moved r to 0.96 in a trial), and only the
// exact check (same frames) applies. Without one, the curves must agree.
void check_compare(const nlohmann::json& compare, double min_r, int repeats_in_move) {
    const double r = compare.value("r", -2.0);
    char line[300];
    std::snprintf(line, sizeof line, "take's timing curve vs the recording's offline curve: r = %.5f over %d frames (at least %.3f)",
                  r, compare.value("frames_compared", 0), min_r);
    if (repeats_in_move == 0) {
        result(r >= min_r, line);
        return;
    }
    std::printf("NOTE: not judged, %d frames of the move reached easecamd twice (it took them faster than the "
                "loop's two ticks): %s\n", repeats_in_move, line + std::strlen("take's "));
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Host-side checks of the kernel-in-the-loop tier's pulled take (tests/kernel/run-kil.sh)"};
    std::string take, offline, recording, compare, truth;
    double min_r = 0.99;
    int max_skips = 0;
    app.add_option("--take", take, "The pulled take folder (analysis.json, frames.y4m)")->required();
    app.add_option("--offline", offline, "easecam extract --json of the take's frames.y4m")->required();
    app.add_option("--recording", recording, "The Y4M recording fed through the loopback")->required();
    app.add_option("--compare", compare, "easecam compare --json of the take against the recording's extract")->required();
    app.add_option("--truth", truth, "easecam_synth's truth JSON of the recording (its move: ts, te)")->required();
    app.add_option("--min-r", min_r, "Least correlation r with the recording's curve");
    app.add_option("--max-skips", max_skips, "Most recorded frames the camera may miss");
    CLI11_PARSE(app, argc, argv);

    nlohmann::json device, off, cmp, tr;
    if (read_json(take + "/analysis.json", device) && read_json(offline, off)) check_same_analysis(device, off);
    if (!read_json(truth, tr)) return failures;
    // The move and the 5-frame stack around it: where a repeated frame changes the speed.
    const int repeats_in_move =
        check_frames(take + "/frames.y4m", recording, max_skips, tr.value("ts", 0) - 2, tr.value("te", 0) + 2);
    if (repeats_in_move >= 0 && read_json(compare, cmp)) check_compare(cmp, min_r, repeats_in_move);
    return failures;
}
