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

// Runs easecam with standard output and standard error kept apart; `before` goes in front of the
// command (an environment variable, or "cd DIR &&").
int easecam_split(const std::string& args, std::string& out, std::string& err, const std::string& before = "");

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int easecam_split(const std::string& args, std::string& out, std::string& err, const std::string& before) {
    std::filesystem::create_directories(kOut);
    const std::string o = kOut + "/last.out", e = kOut + "/last.err";
    const int rc =
        std::system((before + " " + std::string(EASECAM_BINARY) + " " + args + " >" + o + " 2>" + e).c_str());
    out = slurp(o);
    err = slurp(e);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace

TEST_GROUP(Cli){};

// A glTF of a 30 fps take imported into Blender's default 24 fps scene landed on other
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

// The Maya unit (docs/exports.md): by default no linearUnit (values in the scene's unit); asked for,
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
    CHECK_EQUAL(0, easecam("apply " + kTake + " --from 10 --to 20 --frames 4 --start 0", &out));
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

// ---- Command-line habits (docs/cli.md) ---------------------------------------------------------

namespace {

// Every line of a command's stderr starts with "easecam <command>: " (docs/cli.md).
void check_every_line_prefixed(const std::string& err, const std::string& prefix) {
    CHECK_FALSE_TEXT(err.empty(), "no message at all");
    std::istringstream lines(err);
    for (std::string line; std::getline(lines, line);) CHECK_EQUAL_TEXT(0u, line.find(prefix), err.c_str());
}

// A library with take-000007 (the fixture) in LIBRARY/takes/, as `easecam pull` leaves it.
std::string make_library(const std::string& name) {
    const std::string lib = kOut + "/" + name;
    std::filesystem::remove_all(lib);
    std::filesystem::create_directories(lib + "/takes/take-000007");
    std::filesystem::copy_file(kTake + "/analysis.json", lib + "/takes/take-000007/analysis.json");
    return lib;
}

}  // namespace

TEST(Cli, AMistypedCommandOrOptionGetsDidYouMean) {
    std::string out, err;
    CHECK_EQUAL(2, easecam_split("curv " + kTake, out, err));
    STRCMP_CONTAINS("easecam: unknown command 'curv'; did you mean 'curve'?", err.c_str());
    check_every_line_prefixed(err, "easecam: ");
    CHECK_EQUAL(2, easecam_split("exprot " + kTake, out, err));
    STRCMP_CONTAINS("did you mean 'export'?", err.c_str());
    CHECK_EQUAL(2, easecam_split("export " + kTake + " --fromat gltf --from 0 --to 1 -o " + kOut + "/m.gltf", out, err));
    STRCMP_CONTAINS("easecam export: unknown option '--fromat'; did you mean '--format'?", err.c_str());
    check_every_line_prefixed(err, "easecam export: ");
    CHECK_FALSE_TEXT(std::filesystem::exists(kOut + "/m.gltf"), "a mistyped command wrote its file");
    CHECK_EQUAL(2, easecam_split("curve " + kTake + " --smoth binomial", out, err));
    STRCMP_CONTAINS("unknown option '--smoth'; did you mean '--smooth'?", err.c_str());
    CHECK_EQUAL(2, easecam_split("curve " + kTake + " -json", out, err));  // one dash
    STRCMP_CONTAINS("did you mean '--json'", err.c_str());
    CHECK_EQUAL(2, easecam_split("config gett", out, err));  // a subcommand's subcommand
    STRCMP_CONTAINS("easecam config: unknown command 'gett'; did you mean 'get'?", err.c_str());
    CHECK_EQUAL(2, easecam_split("export " + kTake + " --format gltff --from 0 --to 1 -o -", out, err));
    STRCMP_CONTAINS("unknown --format 'gltff'; did you mean 'gltf'?", err.c_str());
    // Nothing close: no guess.
    CHECK_EQUAL(2, easecam_split("curve " + kTake + " --zzzzzz", out, err));
    STRCMP_CONTAINS("easecam curve: unknown option '--zzzzzz' (see 'easecam help curve')", err.c_str());
}

TEST(Cli, HelpCommandAndUsageLineSayEasecam) {
    std::string out, err;
    CHECK_EQUAL(0, easecam_split("help", out, err));
    CHECK_EQUAL(0u, out.find("easecam: gesture timing curves"));
    STRCMP_CONTAINS("Usage: easecam [OPTIONS] SUBCOMMAND", out.c_str());
    STRCMP_CONTAINS("  export ", out.c_str());
    std::string dash_help;
    CHECK_EQUAL(0, easecam_split("--help", dash_help, err));
    CHECK_EQUAL(out, dash_help);
    CHECK_EQUAL(0, easecam_split("help export", out, err));
    STRCMP_CONTAINS("Usage: easecam export [OPTIONS] TAKE", out.c_str());
    STRCMP_CONTAINS("--format", out.c_str());
    CHECK_EQUAL(0, easecam_split("export --help", dash_help, err));
    CHECK_EQUAL(out, dash_help);
    CHECK_EQUAL(0, easecam_split("help config set", out, err));
    STRCMP_CONTAINS("Usage: easecam config set", out.c_str());
    CHECK_EQUAL(2, easecam_split("help exprt", out, err));
    STRCMP_CONTAINS("easecam help: unknown command 'exprt'; did you mean 'export'?", err.c_str());
    // Run by another path than `easecam`: the usage line still says easecam.
    const std::string link = kOut + "/some-other-name";
    std::filesystem::remove(link);
    std::filesystem::create_symlink(EASECAM_BINARY, link);
    CHECK_EQUAL(0, std::system((link + " curve --help >" + kOut + "/usage.txt 2>&1").c_str()));
    const std::string usage = slurp(kOut + "/usage.txt");
    STRCMP_CONTAINS("Usage: easecam curve [OPTIONS] TAKE", usage.c_str());
    CHECK_TEXT(usage.find(kOut) == std::string::npos && usage.find("some-other-name") == std::string::npos, usage.c_str());
    // The deprecated spelling stays out of --help (and so out of the man pages).
    CHECK_EQUAL(0, easecam_split("pull --help", out, err));
    STRCMP_CONTAINS("-L,--library DIR", out.c_str());
    CHECK_TEXT(out.find("  -o") == std::string::npos, out.c_str());
}

// CLI11's own errors (range, missing required, extra argument, bad value) and the commands'.
TEST(Cli, EveryErrorStartsWithTheCommand) {
    std::string out, err;
    CHECK_EQUAL(2, easecam_split("export " + kTake + " --from 0 -o " + kOut + "/x.gltf", out, err));
    STRCMP_CONTAINS("easecam export: --to is required", err.c_str());
    check_every_line_prefixed(err, "easecam export: ");
    CHECK_EQUAL(2, easecam_split("curve " + kTake + " surplus", out, err));
    STRCMP_CONTAINS("easecam curve: unexpected argument 'surplus'", err.c_str());
    CHECK_EQUAL(2, easecam_split("curve " + kTake + " --tolerance -1", out, err));
    check_every_line_prefixed(err, "easecam curve: ");
    STRCMP_CONTAINS("--tolerance", err.c_str());
    CHECK_EQUAL(2, easecam_split("apply " + kTake + " --from 0 --to 1 --keys fitted", out, err));
    check_every_line_prefixed(err, "easecam apply: ");
    CHECK_EQUAL(2, easecam_split("watch --count many", out, err));
    check_every_line_prefixed(err, "easecam watch: ");
    CHECK_EQUAL(2, easecam_split("curve", out, err));
    STRCMP_CONTAINS("easecam curve: TAKE is required", err.c_str());
    CHECK_EQUAL(2, easecam_split("", out, err));
    STRCMP_CONTAINS("easecam: give a command (see 'easecam help')", err.c_str());
    CHECK_EQUAL(2, easecam_split("show /nonexistent/take", out, err));
    check_every_line_prefixed(err, "easecam show: ");
    CHECK_EQUAL(1, easecam_split("info --port /nonexistent/port", out, err));
    check_every_line_prefixed(err, "easecam info: ");
}

// `--json` puts one JSON document on stdout and nothing else, so `easecam curve T --json | jq` works.
TEST(Cli, JsonGoesToStdoutAlone) {
    std::string out, err;
    CHECK_EQUAL(0, easecam_split("curve " + kTake + " --json", out, err));
    auto j = nlohmann::json::parse(out);  // throws (and fails the test) on anything but one document
    CHECK_EQUAL(std::string("easecam-curve"), j["format"].get<std::string>());
    CHECK_EQUAL(60, static_cast<int>(j["timing"].size()));
    CHECK(j.contains("fit") && j.contains("cubic_bezier"));
    CHECK_EQUAL_TEXT(std::string(), err, err.c_str());
    // --json and --json-out write the same document.
    CHECK_EQUAL(0, easecam_split("curve " + kTake + " --json --json-out " + kOut + "/same.json", out, err));
    CHECK_EQUAL(out, slurp(kOut + "/same.json"));
    CHECK_EQUAL(0, std::system(("jq -e .format >/dev/null 2>&1 <" + kOut + "/same.json || ! command -v jq >/dev/null")
                                   .c_str()));
    CHECK_EQUAL(2, easecam_split("curve " + kTake + " --json --csv-out -", out, err));
    STRCMP_CONTAINS("easecam curve: --json prints on standard output", err.c_str());

    CHECK_EQUAL(0, easecam_split("apply " + kTake + " --from 0 --to 2 --json", out, err));
    j = nlohmann::json::parse(out);
    CHECK_EQUAL(61, static_cast<int>(j["samples"].size()));
    DOUBLES_EQUAL(2.0, j["samples"][60]["values"][0].get<double>(), 1e-12);
    CHECK_EQUAL_TEXT(std::string(), err, err.c_str());

    // export: the file goes to -o, the facts to stdout, the warnings to stderr (and into the JSON).
    CHECK_EQUAL(0, easecam_split("export " + kTake + " --from 0 --to 1 --json -o " + kOut + "/j.gltf", out, err));
    j = nlohmann::json::parse(out);
    CHECK_EQUAL(kOut + "/j.gltf", j["file"].get<std::string>());
    CHECK_EQUAL(std::string("gltf"), j["format"].get<std::string>());
    CHECK_EQUAL(61, j["key_count"].get<int>());
    CHECK_EQUAL(1, static_cast<int>(j["warnings"].size()));
    STRCMP_CONTAINS("easecam export: warning: gltf stores seconds", err.c_str());
    CHECK(std::filesystem::file_size(kOut + "/j.gltf") > 1000);
    CHECK_EQUAL(2, easecam_split("export " + kTake + " --from 0 --to 1 --json --format csv -o -", out, err));
    STRCMP_CONTAINS("easecam export: --json prints on standard output, which -o - already fills", err.c_str());
}

// A TAKE may be a take id looked up in the library (-L, else $EASECAM_LIBRARY, ...); a path of
// that name wins.
TEST(Cli, ATakeIdIsLookedUpInTheLibrary) {
    const std::string lib = make_library("library");
    std::string out, err;
    for (const char* id : {"7", "take-000007", "000007"}) {
        CHECK_EQUAL_TEXT(0, easecam_split(std::string("curve ") + id + " -L " + lib, out, err), err.c_str());
        STRCMP_CONTAINS((lib + "/takes/take-000007/analysis.json").c_str(), out.c_str());
    }
    CHECK_EQUAL(0, easecam_split("curve 7 --library " + lib + " --json", out, err));
    CHECK_EQUAL(60, static_cast<int>(nlohmann::json::parse(out)["timing"].size()));
    // show reads the library's folder (the fixture has no store MANIFEST, so show refuses it by that path).
    CHECK_EQUAL(2, easecam_split("show 7 -L " + lib, out, err));
    STRCMP_CONTAINS(("easecam show: '" + lib + "/takes/take-000007' is not a take").c_str(), err.c_str());
    CHECK_EQUAL(0, easecam_split("compare 7 take-000007 -L " + lib, out, err));
    STRCMP_CONTAINS("r = 1.0000", out.c_str());
    // The default library: $EASECAM_LIBRARY.
    CHECK_EQUAL(0, easecam_split("apply 7 --from 0 --to 1 --frames 2", out, err, "EASECAM_LIBRARY=" + lib));
    // Unknown: which library was asked, and what it holds.
    CHECK_EQUAL(2, easecam_split("export 9 --from 0 --to 1 -o " + kOut + "/n.gltf -L " + lib, out, err));
    STRCMP_CONTAINS(("easecam export: '9' is no file or folder here, and the library " + lib +
                     " has no take-000009 (its 1 take nearest to it: take-000007)")
                        .c_str(),
                    err.c_str());
    CHECK_EQUAL(2, easecam_split("curve 3 -L " + kOut + "/no-such-library", out, err));
    STRCMP_CONTAINS("holds no takes (copy them from the appliance with `easecam pull`", err.c_str());
    // A folder named 7 in the working directory wins over the library's take 7.
    const std::string here = kOut + "/cwd";
    std::filesystem::remove_all(here);
    std::filesystem::create_directories(here + "/7");
    std::filesystem::copy_file(kTake + "/analysis.json", here + "/7/analysis.json");
    CHECK_EQUAL(0, easecam_split("curve 7 -L " + lib, out, err, "cd " + here + " &&"));
    STRCMP_CONTAINS("(7/analysis.json)", out.c_str());
    // An empty library name is refused, not taken for the default.
    CHECK_EQUAL(2, easecam_split("curve 7 -L ''", out, err));
    STRCMP_CONTAINS("library folder name is empty", err.c_str());
}

// One spelling for the library: -L/--library; the old `-o DIR` of pull, list and rm still works
// and says it is deprecated.
TEST(Cli, TheOldLibrarySpellingStillWorksWithANote) {
    const std::string lib = kOut + "/old-spelling";
    std::string out, err;
    for (const char* command : {"list", "pull", "rm 1"}) {
        CHECK_EQUAL(1, easecam_split(std::string(command) + " --port /nonexistent/port -o " + lib, out, err));
        const std::string name = std::string(command).substr(0, std::string(command).find(' '));
        STRCMP_CONTAINS(("easecam " + name + ": -o is deprecated for the library, use -L/--library").c_str(), err.c_str());
        check_every_line_prefixed(err, "easecam " + name + ": ");
        CHECK_EQUAL(1, easecam_split(std::string(command) + " --port /nonexistent/port -L " + lib, out, err));
        CHECK_TEXT(err.find("deprecated") == std::string::npos, err.c_str());
    }
    CHECK_EQUAL(2, easecam_split("pull --port /nonexistent/port -o " + lib + " -L " + lib, out, err));
    check_every_line_prefixed(err, "easecam pull: ");
}

// The default --start: 1, the first frame of a new Blender, Maya, Houdini or Nuke scene; 0 for
// After Effects and glTF (docs/cli.md, "The default --start").
TEST(Cli, TheDefaultStartIsTheFirstFrameOfThePackagesScene) {
    std::string out, err;
    const auto start_of = [&](const std::string& args) {
        CHECK_EQUAL_TEXT(0, easecam_split("export " + kTake + " --from 0 --to 1 --json " + args, out, err), err.c_str());
        return nlohmann::json::parse(out)["start_frame"].get<int>();
    };
    CHECK_EQUAL(1, start_of("-o " + kOut + "/s.py"));
    CHECK_EQUAL(1, start_of("-o " + kOut + "/s.anim"));
    CHECK_EQUAL(1, start_of("--format chan -o " + kOut + "/s.chan"));
    CHECK_EQUAL(0, start_of("--format ae -o " + kOut + "/s.txt"));
    CHECK_EQUAL(0, start_of("-o " + kOut + "/s.gltf"));
    CHECK_EQUAL(0, start_of("--start 0 -o " + kOut + "/s0.anim"));  // the flag still decides
    CHECK_EQUAL(0, easecam_split("apply " + kTake + " --from 10 --to 20 --frames 4", out, err));
    CHECK_EQUAL(0u, out.find("frame,seconds,P,x\n1,0.0333333333,0,10\n"));
}
