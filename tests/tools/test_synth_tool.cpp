// easecam_synth end to end: the Y4M and truth JSON it writes are what render_gesture returns.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/y4m.h"
#include "support/synth.h"

#include <CppUTest/TestHarness.h>

namespace {

int run_tool(const std::string& args) {
    const std::string cmd = std::string(EASECAM_TEST_LAUNCHER) + EASECAM_SYNTH_TOOL + " " + args + " >/dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_GROUP(SynthTool) {
    std::string dir;
    void setup() override {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "easecam-synth-XXXXXX").string();
        CHECK(mkdtemp(pattern.data()) != nullptr);
        dir = pattern;
    }
    void teardown() override {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
};

TEST(SynthTool, WritesTheGestureAndItsTruth) {
    const std::string y4m = dir + "/take.y4m", truth = dir + "/truth.json";
    CHECK_EQUAL(0, run_tool("-o " + y4m + " --truth " + truth +
                       " --size 96x72 --fps 60 --ease out --dx 30 --dy 10 --frames 4,12,3"
                       " --noise 1.5 --flicker 0.05 --light-change 0.05 --seed 9"));
    easecam::synth::GestureSpec spec;
    spec.width = 96;
    spec.height = 72;
    spec.fps = 60;
    spec.ease = easecam::synth::Ease::kEaseOut;
    spec.dx = 30;
    spec.dy = 10;
    spec.rest_before = 4;
    spec.move_frames = 12;
    spec.rest_after = 3;
    spec.noise_sigma = 1.5;
    spec.light.flicker = 0.05;
    spec.light.gain_change_per_frame = 0.05;
    spec.seed = 9;
    const auto g = easecam::synth::render_gesture(spec);

    auto reader = easecam::media::Y4mReader::open(y4m);
    CHECK_TRUE(reader.ok());
    CHECK(reader->info().chroma == easecam::media::Chroma::kMono);
    CHECK_EQUAL(60, reader->info().fps_num);
    CHECK_EQUAL(1, reader->info().fps_den);
    std::vector<uint8_t> luma(96 * 72);
    for (const auto& f : g.frames) {
        auto got = reader->read_frame(luma);
        CHECK_TRUE(got.ok() && got.value());
        CHECK(luma == f);
    }
    auto end = reader->read_frame(luma);
    CHECK_TRUE(end.ok() && !end.value());

    std::ifstream in(truth);
    const nlohmann::json j = nlohmann::json::parse(in);
    DOUBLES_EQUAL(60.0, j.at("fps").get<double>(), 0);
    CHECK_EQUAL(96, j.at("width").get<int>());
    CHECK_EQUAL(72, j.at("height").get<int>());
    CHECK_EQUAL(19, j.at("frames").get<int>());
    CHECK_EQUAL(g.ts, j.at("ts").get<int>());
    CHECK_EQUAL(g.te, j.at("te").get<int>());
    CHECK(g.speed == j.at("speed").get<std::vector<double>>());
    CHECK(g.timing == j.at("timing").get<std::vector<double>>());
    CHECK(g.x == j.at("x").get<std::vector<double>>());
    CHECK(g.y == j.at("y").get<std::vector<double>>());
}

TEST(SynthTool, BadUsageExitsWithTwo) {
    CHECK_EQUAL(2, run_tool("--truth " + dir + "/t.json"));                // no -o
    CHECK_EQUAL(2, run_tool("-o " + dir + "/a.y4m --size 160by120"));
    CHECK_EQUAL(2, run_tool("-o " + dir + "/a.y4m --ease bouncy"));
    CHECK_EQUAL(2, run_tool("-o " + dir + "/a.y4m --frames 10,0,10"));
    CHECK_EQUAL(2, run_tool("-o " + dir + "/a.y4m --blur 2"));
    CHECK_EQUAL(1, run_tool("-o " + dir + "/no/such/dir.y4m"));
    CHECK_EQUAL(0, run_tool("--help"));
}
