// Every seed of tests/fuzz/corpus/<target>/ and every past finding of
// tests/fuzz/regressions/<target>/ through the fuzz targets, in the normal build (and under
// ASan + UBSan in the asan preset): a finding that comes back fails here, without clang.
// The checks after the replay pin down what each fixed finding now does instead.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config.h"
#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "fuzz/fuzz_targets.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> files_in(const fs::path& dir) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file()) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    return files;
}

// Runs every file of a folder through a target; returns how many.
std::size_t replay(const easecam::fuzz::Target& target, const fs::path& dir) {
    std::size_t n = 0;
    for (const fs::path& f : files_in(dir)) {
        const std::string bytes = easecam::test::slurp(f.string());
        target.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
        ++n;
    }
    return n;
}

const fs::path kRoot = fs::path(EASECAM_SOURCE_DIR) / "tests/fuzz";

// Peak resident memory of this process (VmHWM), in kB.
long peak_rss_kb() {
    std::ifstream status("/proc/self/status");
    std::string key;
    long value = 0;
    while (status >> key) {
        if (key == "VmHWM:") {
            status >> value;
            return value;
        }
        status.ignore(4096, '\n');
    }
    return -1;
}

std::string analysis_error(const std::string& finding) {
    const auto doc = nlohmann::json::parse(easecam::test::slurp((kRoot / "regressions/take_analysis" / finding).string()));
    auto analysis = std::make_unique<easecam::algo::TakeAnalysis>();
    const easecam::Status s = easecam::store::analysis_from_json(doc, *analysis);
    return s ? std::string("accepted") : s.error().message;
}

bool has(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

// The targets and the host tool build what they keep (scratch folders, buffers, the catalogue of
// named eases) on first use: one replay before the tests start, so that CppUTest's leak check
// sees only what a replay leaves behind.
const bool kFirstUseDone = [] {
    for (const auto& target : easecam::fuzz::kTargets) replay(target, kRoot / "corpus" / target.name);
    return true;
}();

}  // namespace

TEST_GROUP(FuzzRegressions){};

TEST(FuzzRegressions, EverySeedAndEveryPastFindingReplays) {
    const fs::path& root = kRoot;
    std::string summary;
    for (const auto& target : easecam::fuzz::kTargets) {
        const std::size_t seeds = replay(target, root / "corpus" / target.name);
        const std::size_t findings = replay(target, root / "regressions" / target.name);
        CHECK_TRUE_TEXT(seeds > 0, ("no seed corpus for " + std::string(target.name)).c_str());
        summary += (summary.empty() ? "" : ", ") + std::string(target.name) + " " + std::to_string(seeds) + "+" +
                   std::to_string(findings);
    }
    UT_PRINT(("fuzz replay (seeds+findings): " + summary).c_str());
}

// y4m_reader: a 24-byte header claiming 16384x16384 frames made Y4mFileSource allocate (and
// clear) a 256 MB frame buffer for a file without a single frame.
TEST(FuzzRegressions, HugeHeaderWithoutFramesAllocatesNothing) {
    const long before = peak_rss_kb();
    auto source = easecam::media::Y4mFileSource::open((kRoot / "regressions/y4m_reader/huge-frame-no-data.y4m").string());
    CHECK_TRUE(source.ok());
    CHECK_EQUAL(0, source->frame_count());
    easecam::algo::GrayFrame frame;
    CHECK_FALSE(source->frame(0, frame).is_ok());
    const long grown_kb = peak_rss_kb() - before;
    CHECK_TRUE_TEXT(grown_kb < 16 * 1024, ("peak memory grew by " + std::to_string(grown_kb) + " kB").c_str());
}

// take_analysis: a segment bound of 1e300 was converted to int (undefined behaviour, UBSan's
// float-cast-overflow); fractions that do not fit their q8/q30 integer wrapped around; a
// gesture past the last frame was accepted. Each is now bad input, naming the value.
TEST(FuzzRegressions, AnalysisValuesOutOfRangeAreBadInput) {
    STRCMP_CONTAINS("segment is not a frame of the take", analysis_error("segment-ts-1e300.json").c_str());
    STRCMP_CONTAINS("a timing value is out of range", analysis_error("timing-value-overflows-q30.json").c_str());
    STRCMP_CONTAINS("a gesture is not a frame of the take", analysis_error("gesture-past-the-end.json").c_str());
    // The seed, a real take, still reads.
    const auto doc = nlohmann::json::parse(easecam::test::slurp((kRoot / "corpus/take_analysis/take-000001.json").string()));
    auto analysis = std::make_unique<easecam::algo::TakeAnalysis>();
    CHECK_TRUE(easecam::store::analysis_from_json(doc, *analysis).ok());
    CHECK_TRUE(analysis->segment_found);
    CHECK(has(analysis_error("segment-ts-1e300.json"), "analysis: "));
}

// config_file: a value that is not UTF-8 (here camera.id) was accepted, and easecamd then threw
// from the JSON writer and died on its first take, or at --check-config. Now it is refused.
TEST(FuzzRegressions, NonUtf8ConfigValueIsRefused) {
    const std::string text = easecam::test::slurp((kRoot / "regressions/config_file/non-utf8-camera-id.conf").string());
    auto c = easecam::firmware::parse_config(text, "x.conf");
    CHECK_FALSE(c.ok());
    STRCMP_CONTAINS("x.conf:3: camera.id must be UTF-8 text without control characters", c.error().message.c_str());
    auto ok = easecam::firmware::parse_config("[store]\npath = /var/lib/easecam/prises-de-vue-\xc3\xa9t\xc3\xa9\n", "y.conf");
    CHECK_TRUE(ok.ok());  // UTF-8 is fine
    CHECK_EQUAL(std::string("/var/lib/easecam/prises-de-vue-\xc3\xa9t\xc3\xa9"), ok->store.path);
}
