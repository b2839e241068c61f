// Link trouble against the real daemon while it records (docs/reliability.md, "Fault tests"):
// easecamd (in-process, on a thread, the fast simulation paced to about 30 frames a second, a
// scripted button recording three takes) serves its pseudo-terminal link while a host does one
// thing wrong a test: floods it with garbage, sends oversized frames, sends unknown, reply-typed
// and out-of-order frames, disconnects in the middle of a pull, runs a second easecam on the
// port (refused at once: the port is taken exclusively), or talks to it from two programs that
// take no lock. The device must answer errors, keep recording, and lose nothing: its takes
// equal, byte for byte, those of the same session run without a link.
// Not repeated here (tests/protocol covers them): codec damage per byte, bad payloads against the
// sample device, repeats, a cut line through the fault relay with the real programs.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "easecam/common/crc32.h"
#include "easecam/common/protocol/frame.h"
#include "easecam/common/protocol/messages.h"
#include "faults/fault_support.h"
#include "link_client.h"
#include "protocol/process.h"
#include "serial_port.h"
#include "support/scratch_dir.h"
#include "take_library.h"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

using namespace easecam;
using namespace easecam::faults;
namespace proto = easecam::protocol;

namespace {

using Clock = std::chrono::steady_clock;

// Three takes in 1024 frames (34 s paced, unless the host is done sooner): f4-f60, f80-f150,
// f170-f240, then idle.
constexpr const char* kThreeTakes =
    "f4 press\nf5 release\nf60 press\nf61 release\n"
    "f80 press\nf81 release\nf150 press\nf151 release\n"
    "f170 press\nf171 release\nf240 press\nf241 release\n";

host::ClientOptions client_options() {
    host::ClientOptions o;
    o.timeout_ms = 300;
    o.slow_timeout_ms = 2000;
    o.retries = 8;
    return o;
}

std::unique_ptr<host::ByteLink> open_link(const std::string& path,
                                          host::PortClaim claim = host::PortClaim::kExclusive) {
    auto l = host::open_serial(path, claim);
    CHECK_TRUE_TEXT(l.ok(), l.ok() ? "" : l.error().message.c_str());
    return std::move(l.value());
}

std::vector<uint8_t> frame(uint8_t type, uint16_t id, std::span<const uint8_t> payload) {
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    wire.resize(proto::encode_frame(type, id, payload, wire));
    return wire;
}

template <class M>
std::vector<uint8_t> request(const M& m, uint16_t id) {
    std::array<uint8_t, proto::kMaxPayloadBytes> p;
    proto::WireWriter w(p);
    proto::encode(w, m);
    return frame(proto::type_code(proto::MessageType<M>::value), id, w.written());
}

// Reads frames until `want` replies came or `timeout_ms` passed; LIVE notifications are skipped.
struct Reply {
    uint8_t type;
    uint16_t id;
    std::vector<uint8_t> payload;
};
std::vector<Reply> read_replies(host::ByteLink& link, std::size_t want, int timeout_ms) {
    std::vector<Reply> got;
    proto::FrameReceiver rx;
    std::array<uint8_t, 4096> buf;
    const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (got.size() < want && Clock::now() < end) {
        auto n = link.read(buf, 50);
        if (!n) break;
        rx.feed(
            std::span<const uint8_t>(buf.data(), *n),
            [&](const proto::Frame& f) {
                if (f.type != proto::type_code(proto::MsgType::kLive))
                    got.push_back({f.type, f.request_id, {f.payload.begin(), f.payload.end()}});
            },
            [](proto::FrameError) {});
    }
    return got;
}

proto::ErrorCode error_of(const Reply& r) {
    proto::ErrorReply e;
    return proto::decode(r.payload, e) ? e.code : proto::ErrorCode::kOk;
}

// A link that is cut (as a cable pulled) after a set number of bytes were read from it.
class CutAfter final : public host::ByteLink {
public:
    CutAfter(host::ByteLink& inner, uint64_t bytes) : inner_(inner), left_(bytes) {}
    Expected<std::size_t> read(std::span<uint8_t> buf, int timeout_ms) override {
        if (left_ == 0) return make_error("lost the link on " + inner_.name() + ": cut by the test");
        auto n = inner_.read(buf.first(std::min<uint64_t>(buf.size(), left_)), timeout_ms);
        if (n) left_ -= *n;
        return n;
    }
    Status write(std::span<const uint8_t> b) override {
        if (left_ == 0) return make_error("cut by the test");
        return inner_.write(b);
    }
    void discard_input() override { inner_.discard_input(); }
    const std::string& name() const override { return inner_.name(); }
    const char* backend() const override { return inner_.backend(); }

private:
    host::ByteLink& inner_;
    uint64_t left_;
};

// Paces the fast simulation to about the camera's rate, so that the host has time to act while
// a take records. (camera.realtime would pace it too, but then the button's edges come by the
// wall clock and a loaded machine moves them against the frames: not the same takes twice.)
// Once the host is done, `hurry` lets the rest of the session run at full speed.
class Pacer final : public firmware::FrameProbe {
public:
    std::atomic<bool> hurry{false};
    void before_frame() override {}
    void after_frame(firmware::State, firmware::State, int32_t) override {
        if (!hurry) std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
};

bool wait_until(const std::function<bool()>& done, int timeout_ms) {
    const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (Clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

// CppUTest's leak detector is not thread-safe, and four threads allocate here: it is off in this
// program (its own executable), from before the first test to the end.
const bool kLeakDetectorOff = (MemoryLeakWarningPlugin::turnOffNewDeleteOverloads(), true);

}  // namespace

// The daemon's thread and what it uses live here, so that a failed check (which leaves the test
// body at once) still ends the session and joins the thread before they go away. Each test is
// one session: start() runs the session without a link (the reference), starts the linked one
// and connects; finish() lets it end and compares what it stored with the reference.
TEST_GROUP(LinkFaults) {
    std::unique_ptr<test::ScratchDir> dir;
    Pacer pacer;
    firmware::Config cfg;
    firmware::RunOptions options;
    DaemonRun run;
    std::atomic<bool> daemon_done{false};
    std::thread daemon;
    std::string ref_store, store_dir, pty;
    StoreCheck expected;
    std::unique_ptr<host::ByteLink> link;
    std::unique_ptr<host::Client> client;

    void setup() override { dir = std::make_unique<test::ScratchDir>("easecam-linkfaults"); }
    void end_daemon() {
        pacer.hurry = true;
        if (daemon.joinable()) daemon.join();
    }
    void teardown() override {
        client.reset();
        link.reset();
        end_daemon();
        dir.reset();
    }

    void start() {
        const std::string y4m = *dir / "g.y4m";
        CHECK_EQUAL(1024, write_gestures(y4m, 32, 24, 32));
        test::spit(*dir / "takes.btn", kThreeTakes);
        // The same session without a link, as fast as it goes: what must be stored.
        ref_store = *dir / "reference";
        const DaemonRun ref = run_daemon(sim_config(y4m, *dir / "takes.btn", ref_store));
        CHECK_EQUAL_TEXT(0, ref.exit_code, ref.log.c_str());
        expected = check_store(ref_store);
        CHECK_EQUAL(3u, expected.ids.size());

        store_dir = *dir / "store";
        pty = *dir / "easecam.pty";
        cfg = sim_config(y4m, *dir / "takes.btn", store_dir, {{"link.backend", "pty"}, {"link.symlink", pty}});
        options.sim = true;
        options.probe = &pacer;
        daemon = std::thread([this] {
            run = run_daemon(cfg, options);
            daemon_done = true;
        });
        CHECK_TRUE_TEXT(wait_until([&] { return ::access(pty.c_str(), F_OK) == 0; }, 5000), "easecamd made no link");
        link = open_link(pty);
        client = std::make_unique<host::Client>(*link, client_options());
        CHECK(client->hello().ok());
        CHECK_TRUE_TEXT(wait_until([&] { auto i = client->info(); return i && i->state == proto::DeviceState::kRecording; }, 3000),
                        "the first take did not start");
    }

    void wait_for_first_take() {
        CHECK_TRUE_TEXT(wait_until([&] { auto i = client->info(); return i && i->take_count >= 1; }, 6000),
                        "the first take was not stored");
    }

    // After a flood: INFO is still answered and the take still records; the damaged frames the
    // device counted since it had counted `before`.
    uint32_t damaged_frames_since(uint32_t before) {
        auto after = client->info();
        CHECK_TRUE_TEXT(after.ok(), after.ok() ? "" : after.error().message.c_str());
        CHECK(after->state == proto::DeviceState::kRecording);
        return after->link_frames_bad - before;
    }

    // Take 1's files in `library` equal, byte for byte, those the device stored.
    void check_take_one_in(const std::string& library) {
        for (const char* f : {"MANIFEST", "analysis.json", "frames.y4m"})
            CHECK_TRUE_TEXT(test::slurp(store_dir + "/takes/take-000001/" + f) ==
                                test::slurp(library + "/takes/take-000001/" + f), f);
    }

    // The session ends by itself; what it stored is what the session without a link stored.
    void finish(const std::string& report) {
        CHECK_FALSE_TEXT(daemon_done.load(), "the session ended before the test did: make it longer");
        if (link) {
            link->discard_input();
            auto last = client->info();
            CHECK_TRUE_TEXT(last.ok(), last.ok() ? "" : last.error().message.c_str());
        }
        pacer.hurry = true;
        CHECK_TRUE_TEXT(wait_until([&] { return daemon_done.load(); }, 20000), "easecamd did not finish the session");
        end_daemon();
        CHECK_EQUAL_TEXT(0, run.exit_code, run.log.c_str());
        const StoreCheck got = check_store(store_dir);
        CHECK_TRUE_TEXT(got.ok(), got.problems.c_str());
        CHECK_EQUAL(expected.ids.size(), got.ids.size());
        for (store::TakeId id : expected.ids) {
            const std::string name = "/takes/" + store::take_dir_name(id) + "/frames.y4m";
            const std::string want = test::slurp(ref_store + name), have = test::slurp(store_dir + name);
            CHECK_TRUE_TEXT(want == have, (name + ": " + std::to_string(have.size()) + " bytes, the session without a link " +
                                           std::to_string(want.size()) + "\n" + run.log).c_str());
        }
        UT_PRINT(("link trouble while recording: " + report + "; afterwards: " + std::to_string(got.ids.size()) +
                  " takes stored, each verified and its frames identical to the session without a link; nothing lost")
                     .c_str());
    }
};

// 256 KB of random bytes, zeros included (each one a frame boundary).
TEST(LinkFaults, AGarbageFloodIsCountedAndNotAnswered) {
    start();
    const uint32_t bad_before = client->info()->link_frames_bad;
    std::mt19937 rng(7);
    std::vector<uint8_t> garbage(4096);
    for (int chunk = 0; chunk < 64; ++chunk) {
        for (auto& b : garbage) b = static_cast<uint8_t>(rng() % 8 == 0 ? 0 : rng());
        CHECK(link->write(garbage).ok());
    }
    const uint32_t bad_frames = damaged_frames_since(bad_before);
    CHECK(bad_frames >= 1);
    finish("garbage 256 KB: " + std::to_string(bad_frames) +
           " damaged frames counted, none answered, INFO answered, still recording");
}

// 10 KB without a delimiter, three times; and a well-formed body of 5000 bytes (right CRC,
// COBS-encoded), over the 4096-byte limit.
TEST(LinkFaults, OversizedFramesAreCountedAndNotAnswered) {
    start();
    const uint32_t bad_before = client->info()->link_frames_bad;
    std::vector<uint8_t> long_run(10000, 0x5a);
    for (int i = 0; i < 3; ++i) {
        long_run.back() = 0;
        CHECK(link->write(long_run).ok());
        long_run.back() = 0x5a;
    }
    std::vector<uint8_t> body(5000, 0x11);
    body[0] = proto::type_code(proto::MsgType::kGetInfo);
    const uint32_t crc = easecam::crc32(std::span<const uint8_t>(body.data(), body.size() - 4));
    std::memcpy(body.data() + body.size() - 4, &crc, 4);
    std::vector<uint8_t> big(proto::cobs_max_encoded(body.size()) + 2, 0);
    const std::size_t enc = proto::cobs_encode(body, std::span(big).subspan(1));
    big.resize(enc + 2);
    big.back() = 0;
    CHECK(link->write(big).ok());
    const uint32_t bad_frames = damaged_frames_since(bad_before);
    CHECK(bad_frames >= 4);
    finish("4 oversized frames: " + std::to_string(bad_frames) +
           " damaged frames counted, none answered, INFO answered, still recording");
}

// Requests with falling ids sent at once, a reply type, an unknown type, a take that does not
// exist, RECORD start while recording, one id twice.
TEST(LinkFaults, OutOfOrderAndUnexpectedFramesAreAnsweredById) {
    start();
    link->discard_input();
    std::vector<uint8_t> burst;
    const auto add = [&](const std::vector<uint8_t>& f) { burst.insert(burst.end(), f.begin(), f.end()); };
    add(request(proto::GetInfo{}, 950));
    add(request(proto::ListTakes{}, 948));
    add(request(proto::GetTake{999999}, 949));
    add(frame(proto::type_code(proto::MsgType::kTakeList), 946, {}));  // a reply, from the host: ignored
    add(frame(0x42, 945, {}));                                           // no such type
    add(request(proto::Record{proto::RecordAction::kStart}, 944));
    add(request(proto::GetInfo{}, 943));
    add(request(proto::GetInfo{}, 943));  // the same request again: answered again, the same
    CHECK(link->write(burst).ok());
    const auto replies = read_replies(*link, 8, 1500);
    std::map<uint16_t, std::vector<Reply>> by_id;
    for (const Reply& r : replies) by_id[r.id].push_back(r);
    const uint8_t kErr = proto::type_code(proto::MsgType::kError);
    CHECK_EQUAL(7u, replies.size());
    CHECK_EQUAL(proto::type_code(proto::MsgType::kInfo), by_id[950].at(0).type);
    CHECK_EQUAL(proto::type_code(proto::MsgType::kTakeList), by_id[948].at(0).type);
    CHECK_EQUAL(kErr, by_id[949].at(0).type);
    CHECK(error_of(by_id[949].at(0)) == proto::ErrorCode::kNotFound);
    CHECK_EQUAL(0u, by_id[946].size());  // never answered: no reply loops between two devices
    CHECK_EQUAL(kErr, by_id[945].at(0).type);
    CHECK(error_of(by_id[945].at(0)) == proto::ErrorCode::kUnknownType);
    CHECK_EQUAL(kErr, by_id[944].at(0).type);
    CHECK(error_of(by_id[944].at(0)) == proto::ErrorCode::kInvalidState);
    CHECK_EQUAL(2u, by_id[943].size());
    CHECK(by_id[943][0].payload.size() == by_id[943][1].payload.size());
    finish("8 frames out of order (falling ids, a reply type, an unknown type, a missing take, RECORD "
           "while recording, a repeat): 7 answers by id (4 errors, the repeat answered twice alike), the reply "
           "type ignored");
}

// The line is cut after 3 KB of the first take's frames, the port closed; a new connection
// pulls it whole, byte for byte.
TEST(LinkFaults, APullCutMidwayResumesByteIdentical) {
    start();
    wait_for_first_take();
    const std::string library = *dir / "library";
    std::string cut_message;
    {
        auto lib = host::TakeLibrary::open(library);
        CHECK(lib.ok());
        auto cut_port = open_link(pty, host::PortClaim::kShared);  // beside the test's own connection
        CutAfter cut(*cut_port, 3000);
        host::Client c(cut, client_options());
        host::PullOptions o;
        o.frames = true;
        o.include_rejected = true;
        auto r = lib->pull(c, o);
        CHECK_FALSE(r.ok());
        cut_message = r.error().message;
    }  // the port is closed here, mid-transfer
    CHECK(client->info().ok());
    {
        auto lib = host::TakeLibrary::open(library);
        CHECK(lib.ok());
        host::PullOptions o;
        o.frames = true;
        o.include_rejected = true;
        o.ids = {1};
        auto r = lib->pull(*client, o);
        CHECK_TRUE_TEXT(r.ok(), r.ok() ? "" : r.error().message.c_str());
        CHECK_EQUAL(1u, r->pulled.size());
    }
    check_take_one_in(library);
    finish("pull cut after 3 KB: \"" + cut_message + "\"; the next pull resumed and is byte-identical");
}

// A second easecam on the port while this one (the test's connection) pulls: refused at once,
// clearly, and with nothing done; the first's pull completes, byte for byte; once the first
// closes the port, the next easecam gets it.
TEST(LinkFaults, ASecondEasecamOnThePortIsRefusedAtOnce) {
    start();
    wait_for_first_take();
    const auto same_port = host::open_serial(pty);
    CHECK_FALSE(same_port.ok());
    CHECK_EQUAL(host::port_busy_message(pty), same_port.error().message);
    const std::string first_library = *dir / "library-first", second_library = *dir / "library-second";
    std::string first_error;
    std::size_t first_pulled = 0;
    std::thread first([&] {  // no CHECK in a thread
        auto lib = host::TakeLibrary::open(first_library);
        if (!lib) return void(first_error = lib.error().message);
        host::Client c(*link, client_options());
        host::PullOptions o;
        o.frames = true;
        o.include_rejected = true;
        auto r = lib->pull(c, o);
        if (!r) first_error = r.error().message;
        else first_pulled = r->pulled.size();
    });
    const auto t0 = Clock::now();
    const test::RunResult second =
        test::run_command({EASECAM_HOST_TOOL, "pull", "--port", pty, "-L", second_library, "--frames"}, dir->path(), 20000);
    const long second_ms = static_cast<long>(
        std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count());
    first.join();
    CHECK_EQUAL_TEXT(1, second.status, second.err.c_str());
    const std::string want = "easecam pull: " + host::port_busy_message(pty) + "\n";
    CHECK_EQUAL(want, second.err);
    CHECK_TRUE_TEXT(second_ms < 5000, std::to_string(second_ms).c_str());
    CHECK_FALSE(std::filesystem::exists(second_library + "/takes/take-000001"));
    CHECK_TRUE_TEXT(first_error.empty(), first_error.c_str());
    CHECK(first_pulled >= 1);
    check_take_one_in(first_library);
    CHECK(client->info().ok());  // the first keeps its port
    // The lock goes with the first program's port: the next easecam gets it.
    link->discard_input();
    CHECK_FALSE_TEXT(daemon_done.load(), "the session ended before the test did: make it longer");
    client.reset();
    link.reset();
    const test::RunResult next = test::run_command({EASECAM_HOST_TOOL, "info", "--port", pty}, dir->path(), 20000);
    CHECK_EQUAL_TEXT(0, next.status, next.err.c_str());
    finish("a second easecam while the first pulled: refused in " + std::to_string(second_ms) + " ms, exit 1, \"" +
           host::port_busy_message(pty) + "\", nothing pulled; the first's pull (" + std::to_string(first_pulled) +
           " stored so far) complete and byte-identical; once the first closed the port, the next easecam got it");
}

// Two programs that take no lock (a terminal program, a script: PortClaim::kShared) on the same
// port: each reads take 1's analysis.json whole, 20 times. The bytes are shared between the
// readers as the kernel hands them out, so requests fail or are retried; every answer that
// arrives must be right.
TEST(LinkFaults, TwoProgramsWithoutALockGetOnlyRightAnswers) {
    start();
    wait_for_first_take();
    const std::string analysis = test::slurp(store_dir + "/takes/take-000001/analysis.json");
    std::atomic<int> right{0}, wrong{0}, failed{0};
    const auto host_program = [&](uint16_t first_id) {  // no CHECK in a thread: CppUTest's are not thread-safe
        auto port = host::open_serial(pty, host::PortClaim::kShared);
        if (!port) {
            failed += 20;
            return;
        }
        host::ClientOptions o = client_options();
        o.first_request_id = first_id;
        o.retries = 3;
        o.slow_timeout_ms = 300;
        host::Client c(**port, o);
        for (int i = 0; i < 20; ++i) {
            std::string got;
            bool ok = true;
            while (ok && got.size() < analysis.size()) {
                auto chunk = c.read_file(1, "analysis.json", got.size(), 1024);
                if (!chunk || chunk->data.empty()) ok = false;
                else got.append(chunk->data.begin(), chunk->data.end());
            }
            if (!ok) ++failed;
            else if (got == analysis) ++right;
            else ++wrong;
        }
    };
    std::thread a(host_program, 10000), b(host_program, 30000);
    a.join();
    b.join();
    CHECK_EQUAL(0, wrong.load());
    CHECK(right.load() > 0);
    finish("two programs without a lock at once, 40 whole-file reads: " + std::to_string(right.load()) + " right, " +
           std::to_string(failed.load()) + " failed clearly, 0 wrong");
}
