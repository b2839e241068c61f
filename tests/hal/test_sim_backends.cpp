// The simulation backends: scripted button (script grammar, timeline, FIFO), recorded camera
// (timestamps, sequence, drops, stalls, real-time pacing) and the pseudo-terminal link.
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "easecam/common/y4m.h"
#include "easecam/hal/clock.h"
#include "easecam/hal/link.h"
#include "easecam/hal/recorded_camera.h"
#include "easecam/hal/scripted_button.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::hal;
using easecam::test::ScratchDir;

TEST_GROUP(ButtonScript){};

TEST(ButtonScript, ParsesEveryForm) {
    const char* text =
        "# a two-press take\n"
        "0.50 press\n"
        "0.62s release   # trailing comment\n"
        "\n"
        "at 3.25 s press\n"
        "f120 release\n"
        "at f0 press\n";
    auto ev = parse_button_script(text, "t.btn");
    CHECK_TRUE_TEXT(ev.ok(), ev.ok() ? "" : ev.error().message.c_str());
    CHECK_EQUAL(5u, ev->size());
    CHECK_EQUAL(500000000, (*ev)[0].offset_ns);
    CHECK_TRUE((*ev)[0].pressed);
    CHECK_EQUAL(620000000, (*ev)[1].offset_ns);
    CHECK_FALSE((*ev)[1].pressed);
    CHECK_EQUAL(3, (*ev)[1].line);
    CHECK_EQUAL(3250000000, (*ev)[2].offset_ns);
    CHECK_TRUE((*ev)[3].at_frame);
    CHECK_EQUAL(120, (*ev)[3].frame);
    CHECK_EQUAL(0, (*ev)[4].frame);
}

TEST(ButtonScript, ErrorsNameFileAndLine) {
    auto a = parse_button_script("0.5 press\n1.0 squeeze\n", "s.btn");
    CHECK_FALSE(a.ok());
    CHECK(a.error().message.find("s.btn:2:") == 0);
    CHECK(a.error().message.find("squeeze") != std::string::npos);
    CHECK_FALSE(parse_button_script("fx press\n", "s").ok());
    CHECK_FALSE(parse_button_script("-1 press\n", "s").ok());
    CHECK_FALSE(parse_button_script("1.2.3 press\n", "s").ok());
    CHECK_FALSE(parse_button_script("press\n", "s").ok());
    CHECK_FALSE(parse_button_script("1 press now\n", "s").ok());
}

TEST(ButtonScript, TimelineMixesFramesAndSeconds) {
    auto ev = parse_button_script("f30 release\n0.5 press\n", "s");
    ScriptedButton b(std::move(ev.value()));
    CHECK_EQUAL(kNever, b.next_due_ns());  // no time base yet
    const int64_t t0 = 7 * kNsPerSecond, period = kNsPerSecond / 30;
    b.set_time_base(t0, period);
    CHECK_EQUAL(t0 + kNsPerSecond / 2, b.next_due_ns());
    ButtonEdge e[4];
    CHECK_EQUAL(0u, b.read_edges(t0, e).value());
    CHECK_EQUAL(1u, b.read_edges(t0 + kNsPerSecond / 2, e).value());
    CHECK_TRUE(e[0].pressed);
    CHECK_FALSE(b.script_done());
    CHECK_EQUAL(1u, b.read_edges(t0 + 30 * period, e).value());
    CHECK_FALSE(e[0].pressed);
    CHECK_EQUAL(t0 + 30 * period, e[0].timestamp_ns);
    CHECK_TRUE(b.script_done());
}


// What the daemon asks of any hal::Button: a script places its timeline from the first frame it
// is shown (later frames move nothing) and is done once played; a real button has no schedule.
TEST(ButtonScript, TimelineThroughTheButtonInterface) {
    auto ev = parse_button_script("f2 press\n", "s");
    ScriptedButton script(std::move(ev.value()));
    Button& b = script;
    CHECK_TRUE(b.on_timeline());
    CHECK_EQUAL(kNever, b.next_due_ns());  // no frame yet: nothing comes by itself
    CHECK_TRUE(b.schedule_done());
    const int64_t t0 = 3 * kNsPerSecond, period = kNsPerSecond / 30;
    b.on_frame(t0, period);
    b.on_frame(t0 + period, period);  // not a new time base
    CHECK_EQUAL(t0 + 2 * period, b.next_due_ns());
    CHECK_FALSE(b.schedule_done());
    ButtonEdge e[2];
    CHECK_EQUAL(1u, b.read_edges(t0 + 2 * period, e).value());
    CHECK_TRUE(b.schedule_done());

    struct Plain final : Button {
        std::string describe() const override { return "plain"; }
        Expected<std::size_t> read_edges(int64_t, std::span<ButtonEdge>) override { return std::size_t{0}; }
    } plain;
    Button& p = plain;
    CHECK_FALSE(p.on_timeline());
    CHECK_TRUE(p.schedule_done());
    CHECK_EQUAL(kNever, p.next_due_ns());
}
TEST(ButtonScript, FifoCommands) {
    ScratchDir dir("easecam-fifo");
    ScriptedButton b({});
    CHECK(b.open_fifo(dir / "button").ok());
    CHECK(b.wait_fd() >= 0);
    const int w = ::open((dir / "button").c_str(), O_WRONLY | O_NONBLOCK);
    CHECK(w >= 0);
    const char cmd[] = "click\npress\n";
    CHECK_EQUAL(static_cast<ssize_t>(sizeof cmd - 1), ::write(w, cmd, sizeof cmd - 1));
    ::close(w);  // a writer leaving must not make the FIFO report end-of-file for ever
    ButtonEdge e[4];
    auto n = b.read_edges(1000, e);
    CHECK_EQUAL(2u, n.value());  // press now, press now; the click's release is 100 ms later
    CHECK_TRUE(e[0].pressed);
    CHECK_EQUAL(1000 + 100 * kNsPerMs, b.next_due_ns());
    CHECK_EQUAL(1u, b.read_edges(1000 + 100 * kNsPerMs, e).value());
    CHECK_FALSE(e[0].pressed);
    pollfd p{b.wait_fd(), POLLIN, 0};
    CHECK_EQUAL(0, ::poll(&p, 1, 0));  // quiet again
}

namespace {

std::string write_y4m(const std::string& path, int frames, int fps = 30) {
    media::Y4mInfo info;
    info.width = 16;
    info.height = 8;
    info.fps_num = fps;
    info.chroma = media::Chroma::k420;
    auto w = media::Y4mWriter::create(path, info);
    std::vector<uint8_t> luma(16 * 8);
    for (int f = 0; f < frames; ++f) {
        luma.assign(luma.size(), static_cast<uint8_t>(f));
        CHECK(w->write_frame(luma).ok());
    }
    CHECK(w->close().ok());
    return path;
}

}  // namespace

TEST_GROUP(RecordedCamera) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-cam"); }
    void teardown() override { dir.reset(); }
};

TEST(RecordedCamera, FastModeStampsFramesOnTheRecordingsTimeline) {
    ManualClock clock(1000);
    RecordedCameraOptions o;
    o.path = write_y4m(*dir / "a.y4m", 10);
    o.drop_frames = {3, 4};
    o.stalls = {{6, 500}};
    RecordedCamera cam(o, clock);
    auto f = cam.open({});
    CHECK(f.ok());
    CHECK_EQUAL(16, f->width);
    CHECK_EQUAL(30, f->fps_num);
    CHECK_EQUAL(-1, cam.wait_fd());
    CHECK(cam.start().ok());
    std::vector<uint32_t> seq;
    std::vector<int64_t> ts;
    CameraFrame fr;
    for (;;) {
        auto r = cam.next_frame(fr);
        CHECK(r.ok());
        if (r.value() == FrameResult::kEnded) break;
        CHECK(r.value() == FrameResult::kFrame);
        CHECK_EQUAL(static_cast<uint8_t>(fr.sequence), fr.luma.at(3, 3));
        seq.push_back(fr.sequence);
        ts.push_back(fr.timestamp_ns);
        cam.release(fr);
    }
    CHECK_EQUAL(8u, seq.size());
    CHECK_EQUAL(2u, seq[2]);
    CHECK_EQUAL(5u, seq[3]);  // 3 and 4 dropped: a gap, as from a real camera
    const int64_t period = kNsPerSecond / 30;
    CHECK_EQUAL(1000 + 5 * period, ts[3]);
    CHECK_EQUAL(1000 + 6 * period + 500 * kNsPerMs, ts[4]);  // the stall delays 6 and after
    STRCMP_EQUAL("end of recording", cam.end_reason().c_str());
}

TEST(RecordedCamera, RealTimeModeIsPacedByItsTimer) {
    MonotonicClock clock;
    RecordedCameraOptions o;
    o.path = write_y4m(*dir / "b.y4m", 6, 100);
    o.realtime = true;
    RecordedCamera cam(o, clock);
    CHECK(cam.open({}).ok());
    CHECK(cam.wait_fd() >= 0);
    CHECK(cam.start().ok());
    const int64_t t0 = cam.start_ns();  // frame i is due at t0 + i x 10 ms
    int frames = 0;
    CameraFrame fr;
    while (frames < 6) {
        pollfd p{cam.wait_fd(), POLLIN, 0};
        CHECK(::poll(&p, 1, 1000) == 1);
        auto r = cam.next_frame(fr);
        CHECK(r.ok());
        if (r.value() == FrameResult::kFrame) {
            CHECK(clock.now_ns() >= fr.timestamp_ns);  // never early
            ++frames;
            cam.release(fr);
        }
    }
    const int64_t elapsed = clock.now_ns() - t0;
    CHECK(elapsed >= 50 * kNsPerMs);  // 5 periods of 10 ms
    CHECK(elapsed < 2000 * kNsPerMs);
    CHECK(cam.next_frame(fr).value() == FrameResult::kEnded);
}

// A consumer that only asks when the timer fires still learns that the recording is over: the
// timer fires once more after the last frame (the daemon hung otherwise).
TEST(RecordedCamera, RealTimeEndIsSignalledByTheTimer) {
    MonotonicClock clock;
    RecordedCameraOptions o;
    o.path = write_y4m(*dir / "c.y4m", 3, 100);
    o.realtime = true;
    RecordedCamera cam(o, clock);
    CHECK(cam.open({}).ok());
    CHECK(cam.start().ok());
    CameraFrame fr;
    int frames = 0;
    for (int turns = 0; turns < 20; ++turns) {
        pollfd p{cam.wait_fd(), POLLIN, 0};
        CHECK_EQUAL_TEXT(1, ::poll(&p, 1, 1000), "the timer did not fire");
        auto r = cam.next_frame(fr);
        CHECK(r.ok());
        if (r.value() == FrameResult::kEnded) break;
        if (r.value() == FrameResult::kFrame) {
            ++frames;
            cam.release(fr);
        }
    }
    CHECK_EQUAL(3, frames);
    STRCMP_EQUAL("end of recording", cam.end_reason().c_str());
}

TEST(RecordedCamera, InjectionListsParse) {
    auto d = parse_drop_list("5,1,9");
    CHECK(d.ok());
    CHECK_EQUAL(1, (*d)[0]);
    CHECK_FALSE(parse_drop_list("5,x").ok());
    auto s = parse_stall_list("30:500,2:10");
    CHECK(s.ok());
    CHECK_EQUAL(2, (*s)[0].before_frame);
    CHECK_EQUAL(500, (*s)[1].ms);
    CHECK_FALSE(parse_stall_list("30").ok());
}

TEST(RecordedCamera, MissingFileIsAClearError) {
    ManualClock clock;
    RecordedCameraOptions o;
    o.path = *dir / "none.y4m";
    RecordedCamera cam(o, clock);
    auto f = cam.open({});
    CHECK_FALSE(f.ok());
    CHECK(f.error().message.find("none.y4m") != std::string::npos);
}

TEST_GROUP(PtyLink){};

TEST(PtyLink, BytesFlowBothWaysAndTheSymlinkFollowsTheLink) {
    ScratchDir dir("easecam-pty");
    const std::string link_path = dir / "easecam-link";
    {
        auto link = PtyLink::create(link_path);
        CHECK_TRUE_TEXT(link.ok(), link.ok() ? "" : link.error().message.c_str());
        CHECK(link->peer_path().find("/dev/pts/") == 0);
        CHECK_EQUAL(link->peer_path(), std::filesystem::read_symlink(link_path).string());
        const int host = ::open(link_path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
        CHECK(host >= 0);
        // Binary bytes, including ones a cooked terminal would eat or translate.
        const uint8_t out[] = {0x00, 0x03, 0x0a, 0x0d, 0x11, 0x13, 0x7e, 0xff};
        CHECK_EQUAL(sizeof out, link->write(out).value());
        uint8_t got[16] = {};
        pollfd p{host, POLLIN, 0};
        CHECK_EQUAL(1, ::poll(&p, 1, 1000));
        CHECK_EQUAL(static_cast<ssize_t>(sizeof out), ::read(host, got, sizeof got));
        CHECK(std::memcmp(out, got, sizeof out) == 0);
        CHECK_EQUAL(static_cast<ssize_t>(sizeof out), ::write(host, out, sizeof out));
        pollfd q{link->fd(), POLLIN, 0};
        CHECK_EQUAL(1, ::poll(&q, 1, 1000));
        uint8_t back[16] = {};
        CHECK_EQUAL(sizeof out, link->read(back).value());
        CHECK(std::memcmp(out, back, sizeof out) == 0);
        ::close(host);  // the host going away is no hang-up for the device
        CHECK_EQUAL(0u, link->read(back).value());
    }
    CHECK_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link_path)));
}

TEST(PtyLink, SerialPortOpensAPtyPeerRaw) {
    auto pty = PtyLink::create();
    auto serial = SerialLink::open(pty->peer_path());
    CHECK_TRUE_TEXT(serial.ok(), serial.ok() ? "" : serial.error().message.c_str());
    const uint8_t msg[] = {1, 2, 3, 0x0a};
    CHECK_EQUAL(sizeof msg, serial->write(msg).value());
    pollfd p{pty->fd(), POLLIN, 0};
    CHECK_EQUAL(1, ::poll(&p, 1, 1000));
    uint8_t got[8];
    CHECK_EQUAL(sizeof msg, pty->read(got).value());
    CHECK_EQUAL(0x0a, got[3]);
    auto bad = SerialLink::open("/dev/easecam-no-such-tty");
    CHECK_FALSE(bad.ok());
    CHECK(bad.error().message.find("/dev/easecam-no-such-tty") != std::string::npos);
}
