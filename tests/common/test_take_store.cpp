// The take store (common/take_store.h, docs/take-store.md): round trip, ids, corruption found
// on read, space budget, crash-safe updates, and SIGKILL during writes never leaving a broken take.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "easecam/common/analysis_json.h"
#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::store;
using easecam::test::ScratchDir;
using easecam::test::slurp;
using easecam::test::spit;

namespace {

constexpr int kW = 32;
constexpr int kH = 24;

media::Y4mInfo small_info() {
    media::Y4mInfo info;
    info.width = kW;
    info.height = kH;
    info.fps_num = 30;
    info.fps_den = 1;
    info.chroma = media::Chroma::kMono;
    return info;
}

nlohmann::json fake_analysis(int frames) {
    // The shape of analysis_to_json() (values made up: the store does not interpret them).
    auto a = std::make_unique<algo::TakeAnalysis>();
    a->frames = frames;
    for (int t = 2; t < frames - 2; ++t) {
        a->speed_q8[static_cast<std::size_t>(t)] = t * 37;
        a->speed_valid[static_cast<std::size_t>(t)] = 1;
    }
    algo::EngineConfig engine;
    engine.width = kW;
    engine.height = kH;
    return analysis_to_json(*a, engine, {30.0, kW, kH});
}

TakeMeta meta_for(TakeId id, int frames) {
    TakeMeta m;
    m.id = id;
    m.time_utc = utc_timestamp_now();
    m.width = kW;
    m.height = kH;
    m.fps_num = 30;
    m.frames = frames;
    m.stop_reason = "button";
    m.camera = "test";
    m.firmware = "test";
    m.config = {{"camera.backend", "recorded"}};
    return m;
}

// Records one complete take of `frames` frames; returns its id.
TakeId write_take(TakeStore& store, int frames, uint8_t seed = 0, uint64_t reserve = 1 << 20) {
    auto w = store.begin_take(reserve);
    CHECK_TRUE_TEXT(w.ok(), w.ok() ? "" : w.error().message.c_str());
    CHECK(w->start_frames(small_info()).ok());
    std::vector<uint8_t> luma(kW * kH);
    for (int f = 0; f < frames; ++f) {
        for (std::size_t i = 0; i < luma.size(); ++i) luma[i] = static_cast<uint8_t>(seed + f + i);
        CHECK(w->write_frame(luma).ok());
    }
    CHECK(w->finish_frames().ok());
    const TakeId id = w->id();
    CHECK(w->write_file(kAnalysisFile, dump_document(make_analysis_document(fake_analysis(frames),
                                                                            meta_for(id, frames))))
              .ok());
    auto committed = w->commit();
    CHECK_TRUE_TEXT(committed.ok(), committed.ok() ? "" : committed.error().message.c_str());
    return id;
}

TakeStore open_store(const std::string& root, StoreOptions options = {}) {
    auto s = TakeStore::open(root, options);
    CHECK_TRUE_TEXT(s.ok(), s.ok() ? "" : s.error().message.c_str());
    return std::move(s.value());
}

bool contains_text(const std::string& haystack, const char* needle) {
    return haystack.find(needle) != std::string::npos;
}

void flip_byte(const std::string& path, std::size_t offset) {
    std::string bytes = slurp(path);
    bytes[offset] = static_cast<char>(bytes[offset] ^ 0x40);
    spit(path, bytes);
}

}  // namespace

TEST_GROUP(TakeStore) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-store"); }
    void teardown() override { dir.reset(); }
    std::string root() const { return *dir / "store"; }
};

TEST(TakeStore, RoundTripOneTake) {
    TakeStore store = open_store(root());
    CHECK_EQUAL(1u, store.next_id());
    const TakeId id = write_take(store, 12);
    CHECK_EQUAL(1u, id);
    auto ids = store.list();
    CHECK(ids.ok());
    CHECK_EQUAL(1u, ids->size());

    auto take = store.read(id, Verify::kAll);
    CHECK_TRUE_TEXT(take.ok(), take.ok() ? "" : take.error().message.c_str());
    CHECK_TRUE(take->has_frames());
    CHECK_EQUAL(12, take->meta.frames);
    CHECK_EQUAL(kW, take->meta.width);
    STRCMP_EQUAL("button", take->meta.stop_reason.c_str());
    CHECK_FALSE(take->meta.rejected);
    CHECK_EQUAL(12, take->document["frames"].get<int>());
    STRCMP_EQUAL((store.take_path(id) + "/frames.y4m").c_str(), take->file_path(kFramesFile).c_str());

    // The stored frames read back as written.
    auto reader = media::Y4mReader::open(take->file_path(kFramesFile));
    CHECK(reader.ok());
    std::vector<uint8_t> luma(kW * kH);
    for (int f = 0; f < 12; ++f) {
        auto got = reader->read_frame(luma);
        CHECK(got.ok() && got.value());
        CHECK_EQUAL(static_cast<uint8_t>(f + 5), luma[5]);
    }
    // And the folder reads the same through read_take_dir (a copy anywhere).
    std::filesystem::copy(store.take_path(id), *dir / "copy");
    auto copy = read_take_dir(*dir / "copy", Verify::kAll);
    CHECK(copy.ok());
    CHECK_EQUAL(id, copy->meta.id);
}

TEST(TakeStore, IdsAreNeverReused) {
    {
        TakeStore store = open_store(root());
        CHECK_EQUAL(1u, write_take(store, 6));
        CHECK_EQUAL(2u, write_take(store, 6));
        CHECK(store.remove(2).ok());
        CHECK_FALSE(store.contains(2));
        CHECK_EQUAL(3u, write_take(store, 6));
        {
            auto abandoned = store.begin_take(1 << 20);  // destroyed without commit
            CHECK_EQUAL(4u, abandoned->id());
        }
        CHECK_EQUAL(5u, write_take(store, 6));
    }
    // A crash mid-take leaves tmp/take-N.partial; a lost next-id is recomputed past it.
    std::filesystem::create_directories(root() + "/tmp/take-000009.partial");
    std::filesystem::remove(root() + "/next-id");
    TakeStore store = open_store(root());
    CHECK_EQUAL(10u, store.next_id());
    CHECK_FALSE(std::filesystem::exists(root() + "/tmp/take-000009.partial"));
    CHECK_FALSE(store.recovery_log().empty());
    auto ids = store.list();
    CHECK_EQUAL(3u, ids->size());
}

// Across restarts too: the newest take removed, its id is not handed out by the next opening
// (next-id was unreadable because of its newline, and ids came from the takes present).
TEST(TakeStore, IdsAreNeverReusedAcrossReopening) {
    {
        TakeStore store = open_store(root());
        CHECK_EQUAL(1u, write_take(store, 6));
        CHECK_EQUAL(2u, write_take(store, 6));
        CHECK(store.remove(2).ok());
    }
    {
        TakeStore store = open_store(root());
        CHECK_TRUE(store.recovery_log().empty());  // nothing to repair: next-id reads fine
        CHECK_EQUAL(3u, store.next_id());
        CHECK_EQUAL(3u, write_take(store, 6));
    }
    auto ro = TakeStore::open(root(), {.read_only = true});
    CHECK_EQUAL(4u, ro->next_id());
}

TEST(TakeStore, CorruptFramesAreFoundOnFullRead) {
    TakeStore store = open_store(root());
    const TakeId id = write_take(store, 8);
    flip_byte(store.take_path(id) + "/frames.y4m", 200);
    CHECK(store.read(id, Verify::kMetadata).ok());  // sizes still agree
    auto take = store.read(id, Verify::kAll);
    CHECK_FALSE(take.ok());
    CHECK(contains_text(take.error().message, "frames.y4m"));
    CHECK(contains_text(take.error().message, "checksum mismatch"));
}

// A folder that is no take says so by its code (easecam show exits 2 for it), a take that fails
// verification by another (exit 1); the messages stay as they were.
TEST(TakeStore, NoTakeIsToldApartFromABrokenTakeByItsCode) {
    std::filesystem::create_directories(*dir / "empty");
    auto none = read_take_dir(*dir / "empty", Verify::kAll);
    CHECK_FALSE(none.ok());
    CHECK(none.error().code == Error::Code::kNotATake);
    CHECK(contains_text(none.error().message, "is not a take (no MANIFEST)"));
    TakeStore store = open_store(root());
    const TakeId id = write_take(store, 8);
    flip_byte(store.take_path(id) + "/frames.y4m", 200);
    auto broken = store.read(id, Verify::kAll);
    CHECK_FALSE(broken.ok());
    CHECK(broken.error().code == Error::Code::kFailed);
}

TEST(TakeStore, CorruptAnalysisIsFoundOnAnyRead) {
    TakeStore store = open_store(root());
    const TakeId id = write_take(store, 8);
    flip_byte(store.take_path(id) + "/analysis.json", 10);
    auto take = store.read(id, Verify::kMetadata);
    CHECK_FALSE(take.ok());
    CHECK(contains_text(take.error().message, "analysis.json"));
}

TEST(TakeStore, TruncatedFileAndCorruptManifestAreFound) {
    TakeStore store = open_store(root());
    const TakeId a = write_take(store, 8);
    const TakeId b = write_take(store, 8);
    std::filesystem::resize_file(store.take_path(a) + "/frames.y4m", 100);
    auto ta = store.read(a, Verify::kMetadata);
    CHECK_FALSE(ta.ok());
    CHECK(contains_text(ta.error().message, "size mismatch"));
    flip_byte(store.take_path(b) + "/MANIFEST", 20);
    auto tb = store.read(b, Verify::kMetadata);
    CHECK_FALSE(tb.ok());
    CHECK(contains_text(tb.error().message, "MANIFEST"));
}

TEST(TakeStore, ManifestParserRefusesBadInput) {
    Manifest m;
    m.id = 7;
    m.files = {{"frames.y4m", 10, 0xdeadbeef}, {"analysis.json", 3, 1}};
    const std::string text = format_manifest(m);
    auto back = parse_manifest(text, "M");
    CHECK(back.ok());
    CHECK_EQUAL(7u, back->id);
    STRCMP_EQUAL("analysis.json", back->files[0].name.c_str());  // sorted
    CHECK_EQUAL(0xdeadbeefu, back->find("frames.y4m")->crc32);
    CHECK_FALSE(parse_manifest(text.substr(0, text.size() - 1), "M").ok());   // no newline
    CHECK_FALSE(parse_manifest(text + "x\n", "M").ok());                      // after end
    CHECK_FALSE(parse_manifest("easecam-take 9\nid 1\nend crc32 00000000\n", "M").ok());
    std::string evil = text;
    evil.replace(evil.find("frames.y4m"), 10, "../etc/pwd");
    auto e = parse_manifest(evil, "M");
    CHECK_FALSE(e.ok());
    CHECK_FALSE(valid_file_name("../x"));
    CHECK_FALSE(valid_file_name(".hidden"));
    CHECK_TRUE(valid_file_name("frames.y4m"));
}

TEST(TakeStore, BudgetRefusesANewTake) {
    StoreOptions options;
    options.budget_bytes = 40000;
    TakeStore store = open_store(root(), options);
    write_take(store, 8, 0, 20000);  // about 6 kB plus analysis
    auto big = store.begin_take(60000);
    CHECK_FALSE(big.ok());
    CHECK(contains_text(big.error().message, "storage full"));
    // The writer holds a take to its reservation.
    auto w = store.begin_take(2000);
    CHECK(w.ok());
    CHECK(w->start_frames(small_info()).ok());
    std::vector<uint8_t> luma(kW * kH);
    Status last;
    for (int f = 0; f < 5 && last.ok(); ++f) last = w->write_frame(luma);
    CHECK_FALSE(last.ok());
    CHECK(contains_text(last.error().message, "reserved"));
}

namespace {

// Every regular file under a folder, summed afresh (std::filesystem, not the store's code).
uint64_t walked_bytes(const std::string& dir) {
    uint64_t total = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
        if (e.is_regular_file()) total += e.file_size();
    return total;
}

}  // namespace

// space() keeps a running total instead of walking the store (the soak's growing time per take):
// it must equal a fresh walk after every kind of change, after a reopen and after a power cut.
TEST(TakeStore, UsedBytesFollowEveryChangeWithoutAWalk) {
    std::string cut_copy = *dir / "cut";
    {
        TakeStore store = open_store(root());
        const auto same_as_walk = [&](const char* after) {
            auto space = store.space();
            CHECK_TRUE_TEXT(space.ok(), after);
            CHECK_EQUAL_TEXT(walked_bytes(root()), space->used_bytes, after);
            CHECK_EQUAL_TEXT(store.measure_used_bytes(), space->used_bytes, after);
        };
        same_as_walk("a new store");
        std::mt19937 rng(11);
        for (int round = 0; round < 12; ++round) {
            const TakeId id = write_take(store, 3 + static_cast<int>(rng() % 9), static_cast<uint8_t>(round));
            same_as_walk("a take");
            if (round % 3 == 1) {
                CHECK(store.remove(store.list()->front()).ok());
                same_as_walk("a removal");
            }
            if (round % 4 == 2) {
                CHECK(store.set_rejected(id, true).ok());  // replace_files: analysis.json grows
                same_as_walk("an update");
            }
            if (round % 5 == 3) {  // an aborted take: frames written, then abandoned
                auto w = store.begin_take(1 << 20);
                CHECK(w.ok());
                CHECK(w->start_frames(small_info()).ok());
                std::vector<uint8_t> luma(kW * kH, 9);
                for (int f = 0; f < 4; ++f) CHECK(w->write_frame(luma).ok());
                CHECK(w->write_file("notes.txt", "half").ok());
                w->abandon();
                same_as_walk("an abandoned take");
            }
            if (round % 5 == 4) {  // dropped without commit, after a write past its reservation
                auto w = store.begin_take(500);
                CHECK(w.ok());
                CHECK(w->write_file("notes.txt", std::string(400, 'x')).ok());
                CHECK_FALSE(w->append_file("notes.txt", std::string(200, 'y')).ok());
            }
            same_as_walk("a dropped writer");
        }
        auto imported = store.begin_import(40, 1 << 20);
        CHECK(imported.ok());
        const std::string doc = dump_document(make_analysis_document(fake_analysis(6), meta_for(40, 6)));
        CHECK(imported->write_file(kAnalysisFile, {}).ok());
        CHECK(imported->append_file(kAnalysisFile, doc.substr(0, 7)).ok());
        CHECK(imported->append_file(kAnalysisFile, doc.substr(7)).ok());
        CHECK(imported->commit().ok());
        same_as_walk("an import");

        // A power cut mid-take: the store as it is on disk now, a take half written, a removal
        // and an update interrupted.
        auto w = store.begin_take(1 << 20);
        CHECK(w.ok());
        CHECK(w->start_frames(small_info()).ok());
        std::vector<uint8_t> luma(kW * kH, 3);
        for (int f = 0; f < 5; ++f) CHECK(w->write_frame(luma).ok());
        CHECK(w->finish_frames().ok());
        std::filesystem::copy(root(), cut_copy, std::filesystem::copy_options::recursive);
    }
    auto listed = TakeStore::open(cut_copy, {.read_only = true})->list();
    CHECK_TRUE(listed.ok() && listed->size() >= 3);
    const std::string victim = take_dir_name(listed->front());
    std::filesystem::rename(cut_copy + "/takes/" + victim, cut_copy + "/trash/" + victim);
    spit(cut_copy + "/takes/" + take_dir_name(listed->back()) + "/analysis.json.new", "half written");
    {
        TakeStore store = open_store(cut_copy);  // repairs
        CHECK_TRUE(store.recovery_log().size() >= 3);
        CHECK_EQUAL(walked_bytes(cut_copy), store.space()->used_bytes);
        write_take(store, 5);
        CHECK(store.remove(listed->back()).ok());
        CHECK_EQUAL(walked_bytes(cut_copy), store.space()->used_bytes);
    }
    // Reopened: the one walk at open gives the same figure the running total had.
    TakeStore store = open_store(root());
    const uint64_t before = store.space()->used_bytes;
    CHECK_EQUAL(walked_bytes(root()), before);
    write_take(store, 4);
    CHECK(store.remove(store.list()->front()).ok());
    CHECK_EQUAL(walked_bytes(root()), store.space()->used_bytes);
    // A read-only view (another process may be writing) walks each time.
    auto ro = TakeStore::open(root(), {.read_only = true});
    CHECK_EQUAL(walked_bytes(root()), ro->space()->used_bytes);
}

TEST(TakeStore, SecondWriterIsLockedOutReadersAreNot) {
    TakeStore store = open_store(root());
    write_take(store, 6);
    auto second = TakeStore::open(root());
    CHECK_FALSE(second.ok());
    CHECK(contains_text(second.error().message, "in use"));
    StoreOptions ro;
    ro.read_only = true;
    auto reader = TakeStore::open(root(), ro);
    CHECK(reader.ok());
    CHECK(reader->read(1, Verify::kAll).ok());
    CHECK_FALSE(reader->begin_take(1).ok());
}

TEST(TakeStore, RejectedFlagIsUpdatedInPlace) {
    TakeStore store = open_store(root());
    const TakeId id = write_take(store, 6);
    CHECK(store.set_rejected(id, true).ok());
    auto take = store.read(id, Verify::kAll);
    CHECK(take.ok());
    CHECK_TRUE(take->meta.rejected);
    CHECK_TRUE(take->document["take"]["rejected"].get<bool>());
    CHECK_FALSE(std::filesystem::exists(store.take_path(id) + "/analysis.json.new"));
}

TEST(TakeStore, InterruptedUpdateRollsForwardOrBack) {
    TakeId id = 0;
    std::string dir_path;
    {
        TakeStore store = open_store(root());
        id = write_take(store, 6);
        dir_path = store.take_path(id);
    }
    const std::string analysis = dir_path + "/analysis.json";
    const std::string old_text = slurp(analysis);

    // Crash after the MANIFEST was replaced but before the rename: NAME.new is the take.
    nlohmann::json doc = nlohmann::json::parse(old_text);
    doc["take"]["rejected"] = true;
    const std::string new_text = dump_document(doc);
    spit(analysis + ".new", new_text);
    auto m = parse_manifest(slurp(dir_path + "/MANIFEST"), "M");
    for (auto& e : m->files)
        if (e.name == "analysis.json") e = checksum_file(analysis + ".new", e.name).value();
    spit(dir_path + "/MANIFEST", format_manifest(*m));
    StoreOptions ro;
    ro.read_only = true;
    {
        auto reader = TakeStore::open(root(), ro);
        auto take = reader->read(id, Verify::kAll);  // before any repair
        CHECK_TRUE_TEXT(take.ok(), take.ok() ? "" : take.error().message.c_str());
        CHECK_TRUE(take->meta.rejected);
    }
    {
        TakeStore store = open_store(root());  // repairs
        CHECK_EQUAL(new_text, slurp(analysis));
        CHECK_FALSE(std::filesystem::exists(analysis + ".new"));
        CHECK(store.read(id, Verify::kAll).ok());
    }
    // Crash before the MANIFEST was replaced: NAME.new is garbage to drop.
    spit(analysis + ".new", "half written");
    spit(dir_path + "/MANIFEST.tmp", "half");
    TakeStore store = open_store(root());
    CHECK_EQUAL(new_text, slurp(analysis));
    CHECK_FALSE(std::filesystem::exists(analysis + ".new"));
    CHECK_FALSE(std::filesystem::exists(dir_path + "/MANIFEST.tmp"));
    CHECK(store.read(id, Verify::kAll).ok());
}

TEST(TakeStore, ImportKeepsTheGivenId) {
    TakeStore store = open_store(root());
    auto w = store.begin_import(41, 1 << 20);
    CHECK(w.ok());
    const std::string doc = dump_document(make_analysis_document(fake_analysis(6), meta_for(41, 6)));
    CHECK(w->append_file(kAnalysisFile, doc.substr(0, 10)).ok());
    CHECK(w->append_file(kAnalysisFile, doc.substr(10)).ok());
    CHECK(w->commit().ok());
    auto take = store.read(41, Verify::kAll);
    CHECK(take.ok());
    CHECK_FALSE(take->has_frames());
    CHECK_EQUAL(42u, store.next_id());
    CHECK_FALSE(store.begin_import(41, 0).ok());
}

TEST(TakeStore, AnalysisJsonRoundTripIsExact) {
    auto a = std::make_unique<algo::TakeAnalysis>();
    a->frames = 50;
    std::mt19937 rng(7);
    for (int t = 0; t < 50; ++t) {
        const auto i = static_cast<std::size_t>(t);
        a->speed_valid[i] = t >= 2 && t < 48;
        a->speed_q8[i] = a->speed_valid[i] ? static_cast<int32_t>(rng() % 5000) : 0;
        a->marker[i] = {static_cast<int32_t>(rng() % 40000), static_cast<int32_t>(rng() % 30000)};
    }
    a->offset_q8 = 83;
    a->offset_automatic = true;
    a->segment_found = true;
    a->segment = {10, 30};
    a->timing_count = 20;
    int32_t left = 1 << 30;
    for (int i = 0; i < 20; ++i) {
        const int32_t v = i == 19 ? left : static_cast<int32_t>(rng() % (left / 4 + 1));
        a->timing_q30[static_cast<std::size_t>(i)] = v;
        left -= v;
    }
    a->gesture_count = 1;
    a->gestures[0] = a->segment;
    a->marker_automatic = true;
    a->marker_frame = 9;
    algo::EngineConfig engine;
    engine.width = 160;
    engine.height = 120;
    const std::string text = dump_document(analysis_to_json(*a, engine, {30, 160, 120}));
    auto b = std::make_unique<algo::TakeAnalysis>();
    CHECK(analysis_from_json(nlohmann::json::parse(text), *b).ok());
    CHECK_EQUAL(a->frames, b->frames);
    CHECK(std::memcmp(a->speed_q8.data(), b->speed_q8.data(), 50 * sizeof(int32_t)) == 0);
    CHECK(std::memcmp(a->speed_valid.data(), b->speed_valid.data(), 50) == 0);
    CHECK(std::memcmp(a->timing_q30.data(), b->timing_q30.data(), 20 * sizeof(int32_t)) == 0);
    for (int t = 0; t < 50; ++t) {
        CHECK_EQUAL(a->marker[static_cast<std::size_t>(t)].x_q8, b->marker[static_cast<std::size_t>(t)].x_q8);
        CHECK_EQUAL(a->marker[static_cast<std::size_t>(t)].y_q8, b->marker[static_cast<std::size_t>(t)].y_q8);
    }
    CHECK_EQUAL(83, b->offset_q8);
    CHECK_EQUAL(10, b->segment.ts);
    CHECK_EQUAL(30, b->segment.te);
    CHECK_EQUAL(9, b->marker_frame);
}

// SIGKILL at a random moment while a child process records, rejects and removes takes: after
// every kill the store opens, and every take in it verifies completely.
TEST(TakeStore, SigkillDuringWritesNeverLeavesABrokenTake) {
    constexpr int kRounds = 60;
    std::mt19937 rng(12345);
    int killed_mid_write = 0;
    std::size_t takes_seen = 0;
    for (int round = 0; round < kRounds; ++round) {
        const pid_t child = fork();
        if (child == 0) {
            auto s = TakeStore::open(root());
            if (!s) _exit(3);
            for (uint8_t n = 0;; ++n) {
                auto w = s->begin_take(1 << 20);
                if (!w || !w->start_frames(small_info())) _exit(4);
                std::vector<uint8_t> luma(kW * kH, n);
                for (int f = 0; f < 40; ++f)
                    if (!w->write_frame(luma)) _exit(5);
                const TakeId id = w->id();
                if (!w->finish_frames() ||
                    !w->write_file(kAnalysisFile, dump_document(make_analysis_document(
                                                      fake_analysis(40), meta_for(id, 40)))) ||
                    !w->commit())
                    _exit(6);
                if (n % 3 == 1 && !s->set_rejected(id, true)) _exit(7);
                if (n % 4 == 3 && !s->remove(id - 1)) _exit(8);
            }
        }
        // Kill somewhere in the first ~60 ms (a take takes a few ms to write; longer under
        // qemu-user, hence the scale).
        usleep(static_cast<useconds_t>((2000 + rng() % 60000) * EASECAM_TEST_TIME_SCALE));
        kill(child, SIGKILL);
        int status = 0;
        waitpid(child, &status, 0);
        if (WIFSIGNALED(status)) ++killed_mid_write;
        else FAIL_TEST("the writer child exited on its own: it hit an error");

        TakeStore store = open_store(root());
        auto ids = store.list();
        CHECK(ids.ok());
        for (TakeId id : ids.value()) {
            auto take = store.read(id, Verify::kAll);
            CHECK_TRUE_TEXT(take.ok(), take.ok() ? "" : take.error().message.c_str());
            CHECK_EQUAL(40, take->meta.frames);
        }
        takes_seen = ids->size();
        std::error_code ec;
        CHECK(std::filesystem::is_empty(root() + "/tmp", ec));
    }
    CHECK_EQUAL(kRounds, killed_mid_write);
    CHECK(takes_seen > 0);
    UT_PRINT(("SIGKILL rounds: " + std::to_string(kRounds) + ", takes in the store at the end: " +
              std::to_string(takes_seen) + ", every take verified after every kill")
                 .c_str());
}
