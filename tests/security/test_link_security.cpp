// The link's security points (docs/threat-model.md, "The device") against easecamd's real link
// handler (make_link_handler over a real take store, tests/fuzz/fuzz_device.h): the host names
// takes by id only and files by their MANIFEST names, requests and answers are bounded, and
// CONFIG_SET is judged by the very code that reads the configuration file; and the host makes no
// path from what a device says.
// docs/threat-model.md says where each defence lives.
#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config.h"
#include "easecam/common/protocol/frame.h"
#include "easecam/common/protocol/messages.h"
#include "fuzz/fuzz_device.h"
#include "fuzz/fuzz_support.h"
#include "link_client.h"
#include "link_server.h"
#include "protocol/fake_device.h"
#include "protocol/memory_link.h"
#include "support/scratch_dir.h"
#include "take_library.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
namespace proto = easecam::protocol;

namespace {

struct Answer {
    uint8_t type = 0;
    std::vector<uint8_t> payload;
    proto::ErrorCode error() const {
        proto::ErrorReply e;
        return type == proto::type_code(proto::MsgType::kError) && proto::decode(payload, e) ? e.code
                                                                                            : proto::ErrorCode::kOk;
    }
    std::string message() const {
        proto::ErrorReply e;
        return proto::decode(payload, e) ? std::string(e.message) : std::string();
    }
};

class Device {
public:
    Device() {
        device_.fresh_store();
        handler_ = firmware::make_link_handler(device_, device_);
        send_raw(frame(proto::Hello{}, next_id_++));
        CHECK_EQUAL(proto::type_code(proto::MsgType::kHelloReply), answers().at(0).type);
    }
    template <class M>
    static std::vector<uint8_t> frame(const M& m, uint16_t id) {
        std::vector<uint8_t> wire(proto::kMaxWireBytes);
        wire.resize(proto::encode_message(m, id, wire));
        return wire;
    }
    void send_raw(std::span<const uint8_t> bytes) { handler_->on_bytes(bytes); }
    template <class M>
    Answer ask(const M& m) {
        send_raw(frame(m, next_id_++));
        auto a = answers();
        CHECK_EQUAL(1u, a.size());
        return a.at(0);
    }
    // The frames sent since the last call.
    std::vector<Answer> answers() {
        std::vector<Answer> out;
        proto::FrameReceiver rx;
        rx.feed(
            device_.sent,
            [&](const proto::Frame& f) { out.push_back({f.type, {f.payload.begin(), f.payload.end()}}); },
            [](proto::FrameError) { FAIL("the device sent a damaged frame"); });
        device_.sent.clear();
        return out;
    }
    fuzz::FakeDevice& fake() { return device_; }

private:
    fuzz::FakeDevice device_;
    std::unique_ptr<firmware::LinkHandler> handler_;
    uint16_t next_id_ = 1;
};

// The scratch folder is made once per process: before the tests, so the leak check does not count it.
const bool kScratchMade = (fuzz::scratch_dir(), true);

}  // namespace

TEST_GROUP(LinkSecurity){};

// A READ_FILE name is looked up among the take's MANIFEST names, never joined to a path.
TEST(LinkSecurity, FilesAreNamedByTheManifestOnlyNeverByPath) {
    Device d;
    // A file beside the store, which a path from the host could reach.
    test::spit(fuzz::scratch_dir() + "/secret.txt", "SECRET-BYTES");
    const std::string root = d.fake().store()->root();
    const std::vector<std::string> names{"../secret.txt", "../../secret.txt", "/etc/passwd", root + "/../secret.txt",
                                         "analysis.json/../../../secret.txt", "./analysis.json", "MANIFEST", "", ".",
                                         "..", "frames.y4m\n", std::string("analysis.json\0x", 15)};
    int refused = 0;
    for (const std::string& n : names) {
        const Answer a = d.ask(proto::ReadFile{1, n, 0, 4000});
        CHECK_TRUE_TEXT(a.error() == proto::ErrorCode::kNotFound || a.error() == proto::ErrorCode::kBadRequest, n.c_str());
        const std::string bytes(a.payload.begin(), a.payload.end());
        CHECK(bytes.find("SECRET") == std::string::npos);
        ++refused;
    }
    // Ids only: an id that is not a take, and the largest ids, are "not found" (0 is never an id:
    // the request does not decode).
    for (uint32_t id : {0u, 3u, 999999u, 0xFFFFFFFFu}) {
        for (const Answer& a : {d.ask(proto::ReadFile{id, "analysis.json", 0, 100}), d.ask(proto::GetTake{id}),
                                d.ask(proto::DeleteTake{id})})
            CHECK_EQUAL_TEXT(int(id == 0 ? proto::ErrorCode::kBadRequest : proto::ErrorCode::kNotFound), int(a.error()),
                             (std::to_string(id) + ": " + a.message()).c_str());
    }
    // What is listed is served.
    CHECK_EQUAL(proto::type_code(proto::MsgType::kFileData), d.ask(proto::ReadFile{1, "analysis.json", 0, 100}).type);
    CHECK(d.fake().store()->contains(1) && d.fake().store()->contains(2));  // nothing deleted by the refused ones
    UT_PRINT(("path names refused: " + std::to_string(refused) + ", and 12 requests for ids that are not takes").c_str());
}

// Requests are bounded before they are buffered; answers are cut to the frame size.
TEST(LinkSecurity, RequestsAndAnswersAreBounded) {
    Device d;
    // 1 MB without a delimiter: dropped once it passes the largest frame, never answered.
    std::vector<uint8_t> flood(1 << 20, 0x41);
    d.send_raw(flood);
    const uint8_t zero = 0;
    d.send_raw({&zero, 1});
    CHECK_EQUAL(0u, d.answers().size());
    // The largest counts and lengths a request can name: answers fit one frame.
    const Answer file = d.ask(proto::ReadFile{1, "frames.y4m", 0, 0xFFFF});
    CHECK_EQUAL(proto::type_code(proto::MsgType::kFileData), file.type);
    CHECK(file.payload.size() <= proto::kMaxPayloadBytes);
    const Answer list = d.ask(proto::ListTakes{0, 0xFFFF});
    CHECK(list.payload.size() <= proto::kMaxPayloadBytes);
    const Answer series = d.ask(proto::GetSeries{1, proto::SeriesKind::kMarker, 0, 0xFFFF});
    CHECK(series.payload.size() <= proto::kMaxPayloadBytes);
    // INFO counts the flood as one damaged frame.
    proto::Info info;
    const Answer i = d.ask(proto::GetInfo{});
    CHECK(proto::decode(i.payload, info));
    CHECK(info.link_frames_bad >= 1);
}

// CONFIG_SET goes through apply_setting(), as every line of the file does: the same verdict
// and the same reason, and the configuration is not changed by the link.
TEST(LinkSecurity, ConfigSetIsJudgedLikeTheFile) {
    Device d;
    const std::pair<const char*, const char*> cases[] = {
        {"take.max_seconds", "12"},       {"take.max_seconds", "-1"},         {"take.max_seconds", "1e9"},
        {"take.min_frames", "abc"},       {"no.such_key", "1"},               {"camera.id", "bad\x01id"},
        {"camera.id", "\xff\xfe"},        {"store.path", "/tmp/x\n[link]"},   {"link.baud", "115200"},
        {"log.level", "debug"},           {"log.level", "loud"},              {"camera.size", "99999x99999"},
    };
    int same = 0, refused = 0;
    for (const auto& [key, value] : cases) {
        firmware::Config copy = d.fake().config();
        const Status by_file = firmware::apply_setting(copy, key, value);
        const Answer a = d.ask(proto::ConfigSet{key, value});
        CHECK_EQUAL(proto::type_code(proto::MsgType::kError), a.type);  // this device saves nothing
        if (by_file) {
            // Passed the file's rules: refused only as a key the link may not set, or as unsaveable.
            CHECK_TRUE_TEXT(a.error() == proto::ErrorCode::kInvalidState || a.error() == proto::ErrorCode::kIoError, key);
        } else {
            ++refused;
            CHECK_TRUE_TEXT(a.error() == proto::ErrorCode::kBadValue || a.error() == proto::ErrorCode::kNotFound ||
                                a.error() == proto::ErrorCode::kInvalidState,
                            key);
            // A bad value gets the same reason (cut to the error text's 200 bytes).
            if (a.error() == proto::ErrorCode::kBadValue)
                CHECK_TRUE_TEXT(by_file.error().message.rfind(a.message(), 0) == 0,
                                (a.message() + " vs " + by_file.error().message).c_str());
        }
        ++same;
    }
    CHECK(refused >= 8);
    UT_PRINT(("CONFIG_SET: " + std::to_string(same) + " settings judged as the file judges them, " +
              std::to_string(refused) + " refused with the file's reason, none applied")
                 .c_str());
}

// The host treats the device as untrusted: a file name from a device becomes a path only if it
// is a take file's name. (Before this test, `pull` created LIBRARY/partial/take-N/<name> with
// whatever name the device listed: "../../../x" landed outside the library.)
TEST(LinkSecurity, TheHostMakesNoPathFromADevicesFileName) {
    test::ScratchDir dir("easecam-security");
    const std::string library = dir / "library";
    int refused = 0;
    for (const char* evil : {"../../../escape", "/tmp/escape-abs", "..", "MANIFEST", ".hidden", "a/b"}) {
        test::FakeControl control;
        test::FakeCatalog catalog;
        catalog.files41[0].name = evil;  // the first file of take 41, as the device lists it
        catalog.takes[0].files = catalog.files41;
        test::MemoryLink link;
        firmware::LinkServer server(test::sample_identity(), control, catalog, link.sink());
        link.attach(server);
        host::ClientOptions o;
        o.timeout_ms = 5;
        o.slow_timeout_ms = 10;
        host::Client client(link, o);
        auto lib = host::TakeLibrary::open(library);
        CHECK(lib.ok());
        host::PullOptions p;
        p.frames = true;
        p.include_rejected = true;
        auto r = lib->pull(client, p);
        CHECK_FALSE_TEXT(r.ok(), evil);
        CHECK_TRUE_TEXT(r.error().message.find("not a take file's name") != std::string::npos, r.error().message.c_str());
        ++refused;
    }
    // Nothing but the library in the scratch folder, nothing at the absolute path.
    std::error_code ec;
    int entries = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path(), ec)) entries += e.path().filename() != "library";
    CHECK_EQUAL(0, entries);
    CHECK_FALSE(std::filesystem::exists("/tmp/escape-abs"));
    UT_PRINT(("device file names refused by the host: " + std::to_string(refused) + ", no file made outside the library").c_str());
}
