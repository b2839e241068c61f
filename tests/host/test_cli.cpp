// The `easecam` binary end to end: curve -> curve JSON -> export / compare / plot, and the exit
// codes of docs/cli.md (0 ok, 1 failed, 2 bad usage or input).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <sys/wait.h>

#include <CppUTest/TestHarness.h>

namespace {

const std::string kTake = EASECAM_SOURCE_DIR "/tests/host/fixtures/take-0007";
const std::string kOut = EASECAM_BUILD_DIR "/cli";

int easecam(const std::string& args, std::string* output = nullptr) {
    std::filesystem::create_directories(kOut);
    const std::string log = kOut + "/last.log";
    const int rc = std::system((std::string(EASECAM_BINARY) + " " + args + " >" + log + " 2>&1").c_str());
    if (output) {
        std::ifstream in(log);
        std::stringstream s;
        s << in.rdbuf();
        *output = s.str();
    }
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

// Runs easecam with standard output and standard error kept apart.
int easecam_split(const std::string& args, std::string& out, std::string& err);

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int easecam_split(const std::string& args, std::string& out, std::string& err) {
    std::filesystem::create_directories(kOut);
    const std::string o = kOut + "/last.out", e = kOut + "/last.err";
    const int rc = std::system((std::string(EASECAM_BINARY) + " " + args + " >" + o + " 2>" + e).c_str());
    out = slurp(o);
    err = slurp(e);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace

TEST_GROUP(Cli){};

// Issue 20: a glTF of a 30 fps take imported into Blender's default 24 fps scene landed on other
// frames with no word said. At export time a warning on stderr says when --fps is not the take's
// rate and, for the formats that store seconds, where Blender's default 24 fps scene puts the keys.
TEST(Cli, ExportWarnsWhereASceneRateMovesTheKeys) {
    std::string out, err;
    // The take plays 30 fps, its move 60 frames (2 s): a glTF of it lands on 0..48 at 24 fps.
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --from 0 --to 1 -o " + kOut + "/w.gltf", out, err));
    STRCMP_CONTAINS("easecam export: warning: gltf stores seconds", err.c_str());
    STRCMP_CONTAINS("in Blender's default 24 fps scene these keys land on frames 0..48, not 0..60", err.c_str());
    STRCMP_CONTAINS("set the scene to 30 fps before importing, or export with --fps 24", err.c_str());
    CHECK_TEXT(out.find("warning") == std::string::npos, out.c_str());
    // --fps other than the take's: said for every format, with what 24 fps makes of it.
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --fps 25 --from 0 --to 1 --start 1001 -o " + kOut + "/w.py",
                                 out, err));
    STRCMP_CONTAINS("easecam export: warning: --fps 25 is not the take's 30 fps: the keys are timed for a 25 fps "
                    "scene (frames 1001..1051, 2 s); in Blender's default 24 fps scene those frames last 2.083 s",
                    err.c_str());
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --fps 24 --from 0 --to 1 --format glb -o -", out, err));
    STRCMP_CONTAINS("easecam export: warning: --fps 24 is not the take's 30 fps", err.c_str());
    CHECK_TEXT(err.find("stores seconds") == std::string::npos, err.c_str());  // 24 fps: Blender's frames are these
    CHECK_EQUAL(0u, out.find("glTF"));  // stdout is the file alone
    // The take's own rate into a format counting frames: nothing to say.
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --from 0 --to 1 -o " + kOut + "/w.chan", out, err));
    CHECK_EQUAL_TEXT(std::string(), err, err.c_str());
}

// The Maya unit (issue 20): by default no linearUnit (values in the scene's unit); asked for,
// written as given; anything else refused.
TEST(Cli, ExportMayaLinearUnitIsTheScenesUnlessGiven) {
    std::string out, err;
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --from 0 --to 7 -o -  --format maya", out, err));
    CHECK_TEXT(out.find("\nlinearUnit ") == std::string::npos, out.c_str());
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --from 0 --to 7 --format maya --maya-linear-unit m -o -", out, err));
    STRCMP_CONTAINS("\nlinearUnit m;\n", out.c_str());
    CHECK_EQUAL(2, easecam_split("export " + kTake + " --from 0 --to 7 --format maya --maya-linear-unit parsec -o -",
                                 out, err));
    STRCMP_CONTAINS("--maya-linear-unit", err.c_str());
}

TEST(Cli, CurveSummaryAndFilesRoundTripIntoExport) {
    std::string out;
    CHECK_EQUAL(0, easecam("curve " + kTake + " --smooth binomial:1 --frames 45 --json-out " + kOut +
                               "/c.json --csv-out " + kOut + "/c.csv",
                           &out));
    STRCMP_CONTAINS("segment    frames 30..90 (60 frames)", out.c_str());
    STRCMP_CONTAINS("retimed    60 -> 45 frames (resample)", out.c_str());
    STRCMP_CONTAINS("cubic-bezier(", out.c_str());
    const auto j = nlohmann::json::parse(slurp(kOut + "/c.json"));
    CHECK_EQUAL(45, static_cast<int>(j["timing"].size()));
    CHECK_EQUAL(std::string("easecam-curve"), j["format"].get<std::string>());
    CHECK_EQUAL(0, easecam("export " + kOut + "/c.json --format chan --from 0 --to 2 --axis y --start 100 -o " + kOut +
                           "/c.chan"));
    const std::string chan = slurp(kOut + "/c.chan");
    CHECK_EQUAL(0u, chan.find("100\t0\t0\t0"));
    STRCMP_CONTAINS("\n145\t0\t2\t0\t0\t0\t0\n", chan.c_str());
    CHECK_EQUAL(0, easecam("export " + kOut + "/c.csv --fps 30 -o " + kOut + "/c.gltf --from 0,0,0 --to 1,2,3", &out));
    STRCMP_CONTAINS("46 baked keys", out.c_str());
}

TEST(Cli, CompareGivesThePapersCorrelation) {
    std::string out;
    CHECK_EQUAL(0, easecam("compare " + kTake + " " + kTake + " --json", &out));
    const auto j = nlohmann::json::parse(out);
    DOUBLES_EQUAL(1.0, j["r"].get<double>(), 1e-12);
    CHECK_EQUAL(0, easecam("compare " + kTake + " " EASECAM_SOURCE_DIR "/tests/host/fixtures/reference-bell.csv", &out));
    STRCMP_CONTAINS("r = 0.98", out.c_str());
}

TEST(Cli, PlotWritesSvgAndPng) {
    CHECK_EQUAL(0, easecam("plot " + kTake + " " + kTake + " --reference " EASECAM_SOURCE_DIR
                           "/tests/host/fixtures/reference-bell.csv -o " + kOut + "/p.svg"));
    const std::string svg = slurp(kOut + "/p.svg");
    STRCMP_CONTAINS("<svg", svg.c_str());
    CHECK(svg.size() > 10000);
    CHECK_EQUAL(0, easecam("plot " + kTake + " -o " + kOut + "/p.png"));
    const std::string png = slurp(kOut + "/p.png");
    CHECK_EQUAL(0u, png.find("\x89PNG\r\n"));
    CHECK_EQUAL(2, easecam("plot " + kTake + " -o " + kOut + "/p.bmp"));
}

TEST(Cli, BadInputAndUsageExitWithTwoAndSayWhy) {
    std::string out;
    CHECK_EQUAL(2, easecam("curve /nonexistent/take", &out));
    STRCMP_CONTAINS("easecam curve: cannot open '/nonexistent/take'", out.c_str());
    CHECK_EQUAL(2, easecam("export " + kTake + " --format nope --from 0 --to 1 -o " + kOut + "/x", &out));
    STRCMP_CONTAINS("unknown --format 'nope'", out.c_str());
    CHECK_EQUAL(2, easecam("export " + kTake + " --from 0,1 --to 1 -o " + kOut + "/x.gltf", &out));
    STRCMP_CONTAINS("--from has 2 value(s) but --to has 1", out.c_str());
    CHECK_EQUAL(2, easecam("export " + kTake + " --from 0 --to 1 --keys fit -o " + kOut + "/x.mot", &out));
    STRCMP_CONTAINS("baked keys only", out.c_str());
    CHECK_EQUAL(2, easecam("export " + kTake + " --from 0 --to 1", &out));  // no -o
    CHECK_EQUAL(0, easecam("export --list-formats", &out));
    STRCMP_CONTAINS("gltf", out.c_str());
    CHECK_EQUAL(1, easecam("export " + kTake + " --from 0 --to 1 -o /nonexistent-dir/x.gltf", &out));
}

TEST(Cli, ApplyPrintsTheParameterCurve) {
    std::string out;
    CHECK_EQUAL(0, easecam("apply " + kTake + " --from 10 --to 20 --frames 4", &out));
    STRCMP_CONTAINS("frame,seconds,P,x\n0,0,0,10\n", out.c_str());
    STRCMP_CONTAINS("\n4,0.133333333,1,20\n", out.c_str());
}

// The operator's path from a recorded gesture: synthetic video -> extract -> take folder ->
// curve -> glTF and Blender script (the readers' checks are in tests/interop/).
TEST(Cli, FromARecordedGestureToAnimationFiles) {
    const std::string dir = kOut + "/e2e";
    std::filesystem::create_directories(dir + "/take-e2e");
    const int synth = std::system((std::string(EASECAM_SYNTH_TOOL) + " -o " + dir + "/g.y4m --truth " + dir +
                                   "/truth.json --ease inout --frames 15,40,15 >" + dir + "/synth.log 2>&1")
                                      .c_str());
    CHECK_EQUAL(0, WEXITSTATUS(synth));
    CHECK_EQUAL(0, easecam("extract " + dir + "/g.y4m --json -o " + dir + "/take-e2e/analysis.json"));
    std::string out;
    CHECK_EQUAL(0, easecam("curve " + dir + "/take-e2e", &out));
    STRCMP_CONTAINS("ease-in-out", out.c_str());
    CHECK_EQUAL(0, easecam("export " + dir + "/take-e2e --from 0,0,0 --to 0,3,0 --fps 24 -o " + dir + "/move.gltf"));
    CHECK_EQUAL(0, easecam("export " + dir + "/take-e2e --from 0 --to 3 --axis z --keys fit -o " + dir + "/move.py",
                           &out));
    STRCMP_CONTAINS("fitted keys", out.c_str());
    const auto gltf = nlohmann::json::parse(slurp(dir + "/move.gltf"));
    CHECK_EQUAL(std::string("translation"), gltf["animations"][0]["channels"][0]["target"]["path"].get<std::string>());
}

// `extract --threads N` changes where the flow runs, never what it gives: one thread and three
// threads (and the default, one per core) print the same analysis byte for byte; a count out of
// range is bad usage.
TEST(Cli, ExtractThreadsGiveTheSameAnalysis) {
    const std::string dir = kOut + "/threads";
    std::filesystem::create_directories(dir);
    const int synth = std::system((std::string(EASECAM_SYNTH_TOOL) + " -o " + dir + "/g.y4m --truth " + dir +
                                   "/truth.json --ease inout --frames 12,30,12 >" + dir + "/synth.log 2>&1")
                                      .c_str());
    CHECK_EQUAL(0, WEXITSTATUS(synth));
    CHECK_EQUAL(0, easecam("extract " + dir + "/g.y4m --json --threads 1 -o " + dir + "/one.json"));
    CHECK_EQUAL(0, easecam("extract " + dir + "/g.y4m --json --threads 3 -o " + dir + "/three.json"));
    CHECK_EQUAL(0, easecam("extract " + dir + "/g.y4m --json -o " + dir + "/auto.json"));
    const std::string one = slurp(dir + "/one.json");
    CHECK(one.find("\"speed\"") != std::string::npos);
    CHECK_EQUAL(one, slurp(dir + "/three.json"));
    CHECK_EQUAL(one, slurp(dir + "/auto.json"));
    std::string out;
    CHECK_EQUAL(2, easecam("extract " + dir + "/g.y4m --threads 17", &out));
    STRCMP_CONTAINS("--threads", out.c_str());
}
