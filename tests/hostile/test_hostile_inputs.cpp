// Hostile tests (label hostile): special files and oversized files as the host tool's inputs
// (docs/reliability.md; a MANIFEST linked to /dev/zero aborted `show` with bad_alloc, an
// analysis.json linked there made `curve` read 4 GB, a FIFO hung it in open()).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "easecam/common/take_store.h"
#include "hostile/hostile_support.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;
using namespace easecam::test::hostile;

namespace {

// A committed take folder made with the store's own writer, outside any store.
std::string make_take_folder(const ScratchDir& dir) {
    const std::string root = dir / "store";
    auto store = store::TakeStore::open(root, {});
    CHECK_TRUE(store.ok());
    auto w = store->begin_take(1 << 20);
    CHECK_TRUE(w.ok());
    store::TakeMeta meta;
    meta.id = w->id();
    meta.time_utc = "2026-01-01T00:00:00.000Z";
    meta.fps_num = 30;
    nlohmann::json analysis = {{"fps", 30}, {"frames", 0}, {"speed", nlohmann::json::array()}, {"offset", 0}};
    CHECK_TRUE(w->write_file(store::kAnalysisFile, store::dump_document(store::make_analysis_document(analysis, meta))).ok());
    auto id = w->commit();
    CHECK_TRUE(id.ok());
    return store->take_path(*id);
}

}  // namespace

TEST_GROUP(HostileHostInputs) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-hostile-in"); }
    void teardown() override { dir.reset(); }
};

// Defect 8: `show` on a take whose MANIFEST is a link to /dev/zero read until bad_alloc.
TEST(HostileHostInputs, ATakeWhoseManifestIsDevZeroIsRefused) {
    const std::string take = make_take_folder(*dir);
    CHECK_EQUAL(0, ::unlink((take + "/MANIFEST").c_str()));
    CHECK_EQUAL(0, ::symlink("/dev/zero", (take + "/MANIFEST").c_str()));
    auto r = run_limited({"show", take}, dir->path());
    CHECK_TRUE_TEXT(r.status > 0 && r.status < 128, r.err.c_str());  // an error, not a signal or a timeout
    STRCMP_CONTAINS("is a character device, not a regular file", r.err.c_str());
}

// An analysis.json the MANIFEST lists with size 0 that is really /dev/zero (a character device
// has st_size 0): its checksum read never ended.
TEST(HostileHostInputs, ATakeFileThatIsADeviceIsNotChecksummedForever) {
    const std::string take = make_take_folder(*dir);
    store::Manifest m;
    m.id = 1;
    m.files.push_back({std::string(store::kAnalysisFile), 0, 0});
    spit(take + "/MANIFEST", store::format_manifest(m));
    CHECK_EQUAL(0, ::unlink((take + "/analysis.json").c_str()));
    CHECK_EQUAL(0, ::symlink("/dev/zero", (take + "/analysis.json").c_str()));
    auto r = run_limited({"show", take}, dir->path(), 20000);
    CHECK_TRUE_TEXT(r.status > 0 && r.status < 128, r.err.c_str());
    STRCMP_CONTAINS("not a regular file", r.err.c_str());
}

// `curve` on an analysis.json that is /dev/zero read 4 GB; on a FIFO it hung in open().
TEST(HostileHostInputs, ATakeFileThatIsDevZeroOrAFifoIsRefusedAtOnce) {
    const std::string zero = *dir / "zero.json", fifo = *dir / "fifo.json";
    CHECK_EQUAL(0, ::symlink("/dev/zero", zero.c_str()));
    CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
    for (const std::string& input : {zero, fifo}) {
        const auto start = std::chrono::steady_clock::now();
        auto r = run_limited({"curve", input}, dir->path(), 20000);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        CHECK_EQUAL_TEXT(2, r.status, (input + ": " + r.err).c_str());
        STRCMP_CONTAINS("not a regular file", r.err.c_str());
        CHECK_TRUE_TEXT(s < 10, input.c_str());
    }
}

TEST(HostileHostInputs, AnOversizedTakeFileIsRefusedBeforeItIsRead) {
    const std::string big = *dir / "big.csv";
    {
        std::FILE* f = std::fopen(big.c_str(), "w");
        CHECK(f != nullptr);
        CHECK_EQUAL(0, ::ftruncate(::fileno(f), 200ll << 20));  // sparse: 200 MB of nothing
        std::fclose(f);
    }
    auto r = run_limited({"curve", big}, dir->path());
    CHECK_EQUAL_TEXT(2, r.status, r.err.c_str());
    STRCMP_CONTAINS("is larger than", r.err.c_str());
}

