// The host side (host_tool/src/link_client.h, take_library.h): requests encode to the vectors
// and reply vectors decode to the samples' values; the client against the device side in one
// process, through byte faults; and `pull` into a library from a real take store.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "easecam/common/protocol/messages.h"
#include "link_client.h"
#include "link_server.h"
#include "protocol/fake_device.h"
#include "protocol/memory_link.h"
#include "protocol/samples.h"
#include "protocol/take_fixture.h"
#include "support/scratch_dir.h"
#include "take_catalog.h"
#include "progress.h"
#include "library_edit.h"
#include "take_library.h"

#include <CppUTest/TestHarness.h>

namespace proto = easecam::protocol;
namespace fs = std::filesystem;
using namespace easecam;
using namespace easecam::test;

namespace {

std::map<std::string, easecam::test::VectorLine> vectors() {
    std::map<std::string, easecam::test::VectorLine> out;
    for (auto& v : read_vectors())
        if (v.kind == "msg") out[v.fields.at(0)] = v;
    return out;
}

// Answers HELLO itself and every other request with one canned reply; keeps what was sent.
class ScriptLink final : public host::ByteLink {
public:
    std::vector<uint8_t> reply;
    std::vector<uint8_t> last_request;
    Expected<std::size_t> read(std::span<uint8_t> buf, int) override {
        const std::size_t n = std::min(buf.size(), pending_.size());
        std::copy_n(pending_.begin(), n, buf.begin());
        pending_.erase(pending_.begin(), pending_.begin() + long(n));
        return n;
    }
    Status write(std::span<const uint8_t> bytes) override {
        proto::FrameReceiver rx;
        rx.feed(bytes, [&](const proto::Frame& f) {
            if (f.type == proto::type_code(proto::MsgType::kHello)) {
                std::vector<uint8_t> wire(proto::kMaxWireBytes);
                wire.resize(proto::encode_message(proto::HelloReply{1, 4096, "0.1.0", "EC-000042", "easecam-sim"},
                                                  f.request_id, wire));
                pending_.insert(pending_.end(), wire.begin(), wire.end());
                return;
            }
            last_request.assign(bytes.begin(), bytes.end());
            pending_.insert(pending_.end(), reply.begin(), reply.end());
        }, [](proto::FrameError) {});
        return {};
    }
    void discard_input() override {}
    const std::string& name() const override { return name_; }
    const char* backend() const override { return "script"; }

private:
    std::vector<uint8_t> pending_;
    std::string name_ = "script";
};

host::ClientOptions fast_options(uint16_t first_id = 0) {
    host::ClientOptions o;
    o.timeout_ms = 5;  // the memory link answers at once: a timeout only means "lost"
    o.slow_timeout_ms = 10;
    o.retries = 10;
    o.first_request_id = first_id;
    return o;
}

// One request vector through a real Client call, its reply vector back.
void check_call(const std::string& request, const std::string& reply,
                const std::function<void(host::Client&)>& call) {
    const auto v = vectors();
    ScriptLink link;
    link.reply = from_hex(v.at(reply).fields.at(2));
    const auto id = static_cast<uint16_t>(std::stoi(v.at(request).fields.at(1)));
    host::Client client(link, fast_options(static_cast<uint16_t>(id - 1)));  // HELLO takes id - 1
    call(client);
    if (to_hex(link.last_request) != v.at(request).fields.at(2))
        FAIL(("the client's " + request + " differs from the vector").c_str());
}

std::string file_bytes(const std::string& path) { return slurp(path); }

}  // namespace

namespace {

// What is written to stderr (fd 2) from construction to text(): a temporary file meanwhile.
class StderrCapture {
public:
    StderrCapture() : file_(std::tmpfile()) {
        std::fflush(stderr);
        saved_ = ::dup(STDERR_FILENO);
        if (file_) ::dup2(::fileno(file_), STDERR_FILENO);
    }
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;
    ~StderrCapture() {
        restore();
        if (file_) std::fclose(file_);
    }
    std::string text() {
        restore();
        std::string out;
        if (!file_) return "(no capture: tmpfile failed)";
        std::rewind(file_);
        char buf[256];
        for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, file_)) > 0;) out.append(buf, n);
        return out;
    }

private:
    void restore() {
        if (saved_ < 0) return;
        std::fflush(stderr);
        ::dup2(saved_, STDERR_FILENO);
        ::close(saved_);
        saved_ = -1;
    }
    std::FILE* file_;
    int saved_ = -1;
};

}  // namespace

TEST_GROUP(HostVectors){};

TEST(HostVectors, RequestsEncodeToTheVectorsAndRepliesDecodeToTheSamples) {
    {
        const auto v = vectors();
        ScriptLink link;
        host::Client client(link, fast_options(1));
        auto h = client.hello();
        CHECK(h.ok());
        CHECK_EQUAL(std::string("EC-000042"), h->serial);
        // the HELLO the client sent is the vector (ScriptLink answers HELLO itself)
    }
    check_call("get_info", "info", [](host::Client& c) {
        auto i = c.info();
        CHECK(i.ok());
        CHECK(i->state == proto::DeviceState::kRecording);
        CHECK_EQUAL(43u, i->active_take);
        CHECK_EQUAL(1000000000ull, i->storage_free_bytes);
    });
    check_call("list_takes", "take_list", [](host::Client& c) {
        auto rows = c.list_takes();
        CHECK(rows.ok());
        CHECK_EQUAL(2u, rows->size());
        CHECK_EQUAL(std::string("2025-01-01T10:00:00.250Z"), (*rows)[0].time_utc);
        CHECK((*rows)[1].rejected());
        CHECK_EQUAL(8, (*rows)[0].summary.spark_count);
    });
    check_call("get_take", "take_meta", [](host::Client& c) {
        auto t = c.take(41);
        CHECK(t.ok());
        CHECK_EQUAL(2u, t->files.size());
        CHECK_EQUAL(65546u, t->file("frames.y4m")->size);
        CHECK_EQUAL(0xDEADBEEFu, t->file("frames.y4m")->crc32);
    });
    check_call("get_series_speed", "series_speed", [](host::Client& c) {
        auto s = c.series(41, proto::SeriesKind::kSpeed);
        CHECK(s.ok());
        CHECK(*s == sample_speed_q8());
    });
    check_call("read_file", "file_data", [](host::Client& c) {
        CHECK(c.hello().ok());
        auto chunk = c.read_file(41, "frames.y4m", 65536, 1024);
        CHECK(chunk.ok());
        CHECK_EQUAL(10u, chunk->data.size());
    });
    check_call("delete_take", "deleted", [](host::Client& c) { CHECK(c.delete_take(42).ok()); });
    check_call("config_get", "config", [](host::Client& c) {
        auto items = c.config();
        CHECK(items.ok());
        CHECK_EQUAL(std::string("keep_frames"), (*items)[1].key);
    });
    check_call("config_set", "config_set_reply", [](host::Client& c) {
        auto r = c.set_config("fps", "60");
        CHECK(r.ok());
        CHECK_EQUAL(std::string("60"), r->value);
    });
    check_call("record_start", "record_reply", [](host::Client& c) {
        auto r = c.record(proto::RecordAction::kStart);
        CHECK(r.ok());
        CHECK_EQUAL(43u, r->first);
    });
    check_call("subscribe", "subscribed", [](host::Client& c) {
        auto r = c.subscribe(2000);
        CHECK(r.ok());
        CHECK_EQUAL(2000, *r);
    });
}

TEST(HostVectors, DeviceErrorsBecomeMessages) {
    const auto v = vectors();
    ScriptLink link;
    link.reply = from_hex(v.at("error").fields.at(2));
    host::Client client(link, fast_options(13));
    auto t = client.take(49);
    CHECK_FALSE(t.ok());
    STRCMP_EQUAL("no take 49 on the device", t.error().message.c_str());
    CHECK(client.last_error_code() == proto::ErrorCode::kNotFound);
}

TEST(HostVectors, TheProgressBarShowsShareRateAndTimeLeft) {
    host::PullProgress p;
    p.take_id = 42;
    p.file = "frames.y4m";
    p.bytes_done = 500000;
    p.bytes_total = 1000000;
    p.take_index = 1;
    p.take_count = 3;
    const std::string line = host::ProgressBar::render(p, 2.0, 100);
    STRCMP_CONTAINS("take-000042 frames.y4m (2/3)", line.c_str());
    STRCMP_CONTAINS(" 50%", line.c_str());
    STRCMP_CONTAINS("250.0 kB/s", line.c_str());
    STRCMP_CONTAINS("ETA 0:02", line.c_str());
    STRCMP_CONTAINS("[##########", line.c_str());
    CHECK(line.size() <= 100);
    {
        StderrCapture err;
        host::ProgressBar quiet(false);  // not a terminal: draws nothing
        quiet.update(p);
        quiet.clear();
        CHECK_FALSE(quiet.enabled());
        CHECK_EQUAL(std::string(), err.text());
    }
    {
        // The same capture sees a bar that does draw, so an empty one above means "nothing".
        StderrCapture err;
        {
            host::ProgressBar drawn(true);
            drawn.update(p);
        }
        STRCMP_CONTAINS("take-000042 frames.y4m (2/3)", err.text().c_str());
    }
}

TEST(HostVectors, TakeIdsParse) {
    CHECK_EQUAL(42u, *host::parse_take_id("42"));
    CHECK_EQUAL(42u, *host::parse_take_id("take-000042"));
    CHECK_FALSE(host::parse_take_id("0").has_value());
    CHECK_FALSE(host::parse_take_id("take-x").has_value());
    CHECK_FALSE(host::parse_take_id("99999999999").has_value());
}

TEST_GROUP(HostAgainstDevice) {
    FakeControl control;
    FakeCatalog catalog;
    std::unique_ptr<MemoryLink> link;
    std::unique_ptr<firmware::LinkServer> server;
    void connect(ByteFaults faults, uint32_t seed = 1) {
        link = std::make_unique<MemoryLink>(faults, seed);
        server = std::make_unique<firmware::LinkServer>(sample_identity(), control, catalog, link->sink());
        link->attach(*server);
    }
};

TEST(HostAgainstDevice, EveryCallWorksOnACleanLine) {
    connect({});
    host::Client c(*link, fast_options());
    CHECK(c.info().ok());
    CHECK_EQUAL(2u, c.list_takes()->size());
    CHECK(c.series(41, proto::SeriesKind::kMarker)->size() == sample_marker_q8().size());
    CHECK(c.series(41, proto::SeriesKind::kTiming).value() == sample_timing_q30());
    CHECK_EQUAL(2u, c.config()->size());
    CHECK_FALSE(c.set_config("fps", "500").ok());
    CHECK(c.last_error_code() == proto::ErrorCode::kBadValue);
    STRCMP_CONTAINS("10..120", c.set_config("fps", "500").error().message.c_str());
    CHECK(c.subscribe(1000).ok());
    server->publish_live({43, 5, 700, 80 * 256, 61 * 256, true, 875}, link->now_ms);
    auto live = c.next_live(100);
    CHECK(live.ok() && live->has_value());
    CHECK_EQUAL(700, (*live)->speed_q8);
    CHECK_EQUAL(2, (*live)->version);
    CHECK((*live)->has_marker());
    CHECK_EQUAL(61 * 256, (*live)->marker_y_q8);
    CHECK_EQUAL(875, (*live)->reliable_permille);
    CHECK_EQUAL(0u, c.counters().resends);
}

// LIVE_PICTURE: the client keeps the newest picture aside (LIVE still queues in order), and
// neither disturbs a request's answer.
TEST(HostAgainstDevice, TheClientKeepsTheNewestLivePicture) {
    connect({});
    host::Client c(*link, fast_options());
    CHECK_EQUAL(proto::kProtocolVersion, c.hello()->version);
    CHECK(c.subscribe(5000).ok());
    std::vector<uint8_t> frame(64 * 48);
    for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = uint8_t(i % 64 * 4);
    CHECK_FALSE(c.take_picture().has_value());
    server->publish_picture({frame.data(), 64, 48, 64, 100, 43, 7}, link->now_ms);
    server->publish_picture({frame.data(), 64, 48, 64, 400, 43, 16}, link->now_ms);
    server->publish_live({43, 16, 700, 80 * 256, 61 * 256, true, 875}, link->now_ms);
    CHECK(c.info().ok());  // the notifications arrive while the client waits for this answer
    auto live = c.next_live(100);
    CHECK(live.ok() && live->has_value());
    CHECK_EQUAL(16u, (*live)->frame);
    auto p = c.take_picture();
    CHECK(p.has_value());
    CHECK_EQUAL(1u, p->seq);  // the newest; the first was replaced
    CHECK_EQUAL(16u, p->frame);
    CHECK_EQUAL(43u, p->take_id);
    CHECK_EQUAL(64, p->width);  // 64 x 48 fits as it is
    CHECK_EQUAL(48, p->height);
    CHECK(p->luma == frame);
    CHECK_FALSE(c.take_picture().has_value());
    CHECK_EQUAL(0u, c.counters().stale);
}

// A host that speaks only version 1 (as the first easecam did) still gets every LIVE, without
// the marker's state.
TEST(HostAgainstDevice, AVersionOneHostStillGetsLiveUpdates) {
    connect({});
    auto options = fast_options();
    options.protocol_max = 1;
    host::Client c(*link, options);
    CHECK_EQUAL(1, c.hello()->version);
    CHECK(c.subscribe(1000).ok());
    server->publish_live({43, 5, 700, 80 * 256, 61 * 256, true, 875}, link->now_ms);
    auto live = c.next_live(100);
    CHECK(live.ok() && live->has_value());
    CHECK_EQUAL(1, (*live)->version);
    CHECK_EQUAL(700, (*live)->speed_q8);
    CHECK_EQUAL(80 * 256, (*live)->marker_x_q8);
    CHECK_FALSE((*live)->has_marker());
}

TEST(HostAgainstDevice, ReadsEndByteExactThroughFaults) {
    // chunks sized for the line, as pull does; at 1 in 100 only the first 4 kB (it is slow)
    for (auto [rate, len, bytes] : {std::tuple{1e-3, 512, 65546}, std::tuple{1e-2, 24, 4096}}) {
        connect(ByteFaults::mixed(rate), 7);
        auto options = fast_options();
        options.retries = 30;
        host::Client c(*link, options);
        std::vector<uint8_t> got;
        while (got.size() < std::size_t(bytes)) {
            auto chunk = c.read_file(41, "frames.y4m", got.size(), uint16_t(len));
            CHECK_TRUE_TEXT(chunk.ok(), chunk.ok() ? "" : chunk.error().message.c_str());
            got.insert(got.end(), chunk->data.begin(), chunk->data.end());
        }
        CHECK(std::equal(got.begin(), got.end(), catalog.frames_file.begin()));
        CHECK(c.counters().resends > 0);  // the faults did hit
        CHECK(link->counts().flipped + link->counts().dropped > 0);
    }
}

TEST(HostAgainstDevice, ARestartedDeviceIsGreetedAgain) {
    connect({});
    host::Client c(*link, fast_options());
    CHECK(c.info().ok());
    server->on_link_reset();  // as after a reboot: no HELLO state
    CHECK(c.info().ok());
    CHECK_EQUAL(2u, c.counters().hellos);
}

TEST_GROUP(Pull) {
    ScratchDir device_dir{"easecam-dev"};
    ScratchDir library_dir{"easecam-lib"};
    std::unique_ptr<store::TakeStore> device;
    std::unique_ptr<firmware::StoreCatalog> catalog;
    FakeControl control;
    std::unique_ptr<MemoryLink> link;
    std::unique_ptr<firmware::LinkServer> server;
    std::vector<uint32_t> ids;

    void setup() override {
        auto s = store::TakeStore::open(device_dir.path(), {});
        CHECK(s.ok());
        device = std::make_unique<store::TakeStore>(std::move(s.value()));
        ids.push_back(make_fixture_take(*device, {64, 48, 40, 1, false, true}));
        ids.push_back(make_fixture_take(*device, {64, 48, 30, 2, false, true}));
        ids.push_back(make_fixture_take(*device, {64, 48, 20, 3, true, true}));  // rejected
        catalog = std::make_unique<firmware::StoreCatalog>(*device);
        CHECK(catalog->refresh().ok());
        control.active = 0;
        control.state_now = proto::DeviceState::kIdle;
    }
    void connect(ByteFaults faults, uint32_t seed = 1) {
        server.reset();
        link = std::make_unique<MemoryLink>(faults, seed);
        server = std::make_unique<firmware::LinkServer>(sample_identity(), control, *catalog, link->sink());
        link->attach(*server);
    }
    host::PullReport pull(host::PullOptions o, host::ClientOptions co = fast_options()) {
        host::Client c(*link, co);
        auto lib = host::TakeLibrary::open(library_dir.path());
        CHECK(lib.ok());
        auto r = lib->pull(c, o);
        CHECK_TRUE_TEXT(r.ok(), r.ok() ? "" : r.error().message.c_str());
        return r.value();
    }
    void check_same(uint32_t id, bool frames) {
        const std::string dev = device->take_path(id);
        const std::string lib = library_dir.path() + "/takes/" + store::take_dir_name(id);
        CHECK(file_bytes(dev + "/analysis.json") == file_bytes(lib + "/analysis.json"));
        if (frames) {
            CHECK(file_bytes(dev + "/frames.y4m") == file_bytes(lib + "/frames.y4m"));
            CHECK(file_bytes(dev + "/MANIFEST") == file_bytes(lib + "/MANIFEST"));
        } else {
            CHECK_FALSE(fs::exists(lib + "/frames.y4m"));
        }
    }
};

TEST(Pull, TheCatalogShowsTheStore) {
    CHECK_EQUAL(3u, catalog->take_count());
    const auto* t = catalog->find(ids[0]);
    CHECK(t != nullptr);
    CHECK_EQUAL(40u, t->summary.frames);
    CHECK_EQUAL(1333u, t->summary.duration_ms);
    CHECK_EQUAL(64, t->summary.width);
    CHECK(t->summary.flags & proto::kTakeFramesStored);
    CHECK(catalog->find(ids[2])->summary.flags & proto::kTakeRejected);
    CHECK_EQUAL(proto::kSparkPoints, t->summary.spark_count);
    CHECK_EQUAL(2u, t->files.size());
    std::span<const int32_t> speed;
    CHECK(catalog->series(ids[0], proto::SeriesKind::kSpeed, speed));
    CHECK_EQUAL(40u, speed.size());
    CHECK_EQUAL(proto::kUndefinedSpeed, speed[0]);
    CHECK_EQUAL(80 + 800 + 1, speed[20]);  // offset + bell peak + seed
    CHECK_EQUAL(speed[20], t->summary.peak_speed_q8);
    // a take added later shows up after refresh(); a removed one disappears
    const uint32_t later = make_fixture_take(*device, {64, 48, 10, 4, false, false});
    CHECK(catalog->find(later) == nullptr);
    CHECK(catalog->refresh().ok());
    CHECK(catalog->find(later) != nullptr);
    firmware::ErrorText why;
    CHECK(catalog->remove(later, why) == proto::ErrorCode::kOk);
    CHECK(catalog->find(later) == nullptr);
    CHECK_FALSE(device->contains(later));
}

TEST(Pull, PullsNewTakesByteExactThroughFaultsAndNothingTheSecondTime) {
    connect(ByteFaults::mixed(1e-3), 3);
    host::PullOptions o;
    o.frames = true;
    auto first = pull(o);
    CHECK_EQUAL(2u, first.pulled.size());
    CHECK_EQUAL(1u, first.skipped_rejected.size());  // rejected: only with --all
    check_same(ids[0], true);
    check_same(ids[1], true);
    auto second = pull(o);
    CHECK_EQUAL(0u, second.pulled.size());
    CHECK_EQUAL(2u, second.up_to_date.size());
    CHECK_EQUAL(0u, second.bytes);
    o.include_rejected = true;
    auto third = pull(o);
    CHECK_EQUAL(1u, third.pulled.size());
    check_same(ids[2], true);
    CHECK_FALSE(fs::exists(library_dir.path() + "/partial/" + store::take_dir_name(ids[0])));
}

TEST(Pull, WithoutFramesThenFramesLater) {
    connect({});
    auto a = pull({});
    CHECK_EQUAL(2u, a.pulled.size());
    check_same(ids[0], false);
    host::PullOptions o;
    o.frames = true;
    o.ids = {ids[0]};
    auto b = pull(o);
    CHECK_EQUAL(1u, b.pulled.size());
    check_same(ids[0], true);
}

// The library is the one source of truth: a take re-cut there (easecam cut, serve's drag) is
// complete for pull, not out of date, until the device's own analysis changes.
TEST(Pull, ATakeReCutInTheLibraryKeepsItsCut) {
    connect({});
    host::PullOptions o;
    o.frames = true;
    pull(o);
    const std::string lib_take = library_dir.path() + "/takes/" + store::take_dir_name(ids[0]);
    auto cut = host::cut_take(library_dir.path(), ids[0], host::FrameSpan{12, 28});
    CHECK_TRUE_TEXT(cut.ok(), cut.ok() ? "" : cut.error().message.c_str());
    const std::string recut = file_bytes(lib_take + "/analysis.json");
    CHECK(recut != file_bytes(device->take_path(ids[0]) + "/analysis.json"));
    auto again = pull(o);
    CHECK_EQUAL(0u, again.pulled.size());
    CHECK_EQUAL(2u, again.up_to_date.size());
    CHECK(file_bytes(lib_take + "/analysis.json") == recut);
    // A second cut keeps the recorded analysis's fingerprint: still up to date.
    CHECK(host::cut_take(library_dir.path(), ids[0], host::FrameSpan{14, 26}).ok());
    CHECK_EQUAL(0u, pull(o).pulled.size());
    // The device's analysis changes (the designer rejects the take): the library follows it.
    CHECK(device->set_rejected(ids[0], true).ok());
    CHECK(catalog->refresh().ok());
    o.include_rejected = true;
    auto after = pull(o);
    CHECK(std::find(after.pulled.begin(), after.pulled.end(), ids[0]) != after.pulled.end());
    check_same(ids[0], true);
}

TEST(Pull, ACorruptLocalCopyIsPulledAgain) {
    connect({});
    host::PullOptions o;
    o.frames = true;
    pull(o);
    const std::string lib_frames = library_dir.path() + "/takes/" + store::take_dir_name(ids[1]) + "/frames.y4m";
    std::string bytes = file_bytes(lib_frames);
    bytes[bytes.size() / 2] ^= 0x40;
    spit(lib_frames, bytes);
    auto r = pull(o);
    CHECK_EQUAL(1u, r.repaired.size());
    CHECK_EQUAL(ids[1], r.repaired[0]);
    check_same(ids[1], true);
}

TEST(Pull, ACutLineFailsClearlyAndTheNextRunResumes) {
    connect({});
    host::PullOptions o;
    o.frames = true;
    o.ids = {ids[0]};
    const uint64_t total = catalog->find(ids[0])->files[1].size + catalog->find(ids[0])->files[0].size;
    link->cut_after(total / 2);
    {
        host::Client c(*link, fast_options());
        auto lib = host::TakeLibrary::open(library_dir.path());
        auto r = lib->pull(c, o);
        CHECK_FALSE(r.ok());
        STRCMP_CONTAINS("lost the link", r.error().message.c_str());
        STRCMP_CONTAINS(store::take_dir_name(ids[0]).c_str(), r.error().message.c_str());
    }
    CHECK_FALSE(fs::exists(library_dir.path() + "/takes/" + store::take_dir_name(ids[0])));
    link->mend();
    server->on_link_reset();
    auto r = pull(o);
    CHECK_EQUAL(1u, r.pulled.size());
    CHECK(r.bytes < total * 3 / 4);  // resumed, not started again
    check_same(ids[0], true);
}
