// Live pictures end to end: easecamd --sim --realtime plays a synthetic gesture at 30 frames/s,
// a scripted button records one take of it, and the host's link client, subscribed over the
// pseudo-terminal, collects LIVE_PICTURE notifications while idle and while recording. Each
// picture must be the box-filtered downscale of the very frame it names (the recording's frame
// by sequence number when idle, the stored take's frame while recording), and they must come
// at most one per 250 ms of capture time. About 5 s of wall clock.
#include <sys/stat.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "easecam/common/protocol/messages.h"
#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "link_client.h"
#include "protocol/process.h"
#include "serial_port.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;

namespace {

// Frame `index` of a y4m file, as luma.
std::vector<uint8_t> frame_of(const std::string& path, int64_t index, int& width, int& height) {
    auto reader = media::Y4mReader::open(path);
    if (!reader) FAIL(reader.error().message.c_str());
    width = reader->info().width;
    height = reader->info().height;
    std::vector<uint8_t> luma(reader->info().luma_bytes());
    if (Status s = reader->seek(index); !s) FAIL(s.error().message.c_str());
    auto got = reader->read_frame(luma);
    if (!got || !*got) FAIL(("no frame " + std::to_string(index) + " in " + path).c_str());
    return luma;
}

// The picture's pixels against this test's own box filter of the frame (k from the sizes).
void check_picture_is_the_frame(const host::LivePictureEvent& p, const std::string& y4m, int64_t index) {
    int w = 0, h = 0;
    const auto luma = frame_of(y4m, index, w, h);
    const std::string what = "picture " + std::to_string(p.seq) + " (frame " + std::to_string(index) + " of " + y4m + ")";
    const protocol::LivePictureSize size = protocol::live_picture_size(w, h);
    CHECK_EQUAL_TEXT(size.width, p.width, what.c_str());
    CHECK_EQUAL_TEXT(size.height, p.height, what.c_str());
    CHECK_TEXT(p.width <= 80 && p.height <= 60, what.c_str());
    const int k = w / p.width;
    CHECK_EQUAL_TEXT(std::size_t(p.width) * p.height, p.luma.size(), what.c_str());
    for (int py = 0; py < p.height; ++py)
        for (int px = 0; px < p.width; ++px) {
            int sum = 0;
            for (int y = py * k; y < py * k + k; ++y)
                for (int x = px * k; x < px * k + k; ++x) sum += luma[std::size_t(y) * std::size_t(w) + std::size_t(x)];
            const int want = (sum + k * k / 2) / (k * k);
            const int got = p.luma[std::size_t(py) * p.width + std::size_t(px)];
            if (got != want)
                FAIL((what + ": pixel " + std::to_string(px) + "," + std::to_string(py) + " is " + std::to_string(got) +
                      ", the frame's block mean is " + std::to_string(want))
                         .c_str());
        }
}

}  // namespace

TEST_GROUP(LivePictureSim){};

TEST(LivePictureSim, ASubscribedHostSeesTheCameraIdleAndRecording) {
    ScratchDir dir("easecam-livepic");
    // 60 still frames, a 30-frame move, 30 still: 4 s at 30 frames/s; a take from frame 60 to 105
    const std::string frames = dir / "gesture.y4m";
    const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + frames +
                              " --frames 60,30,30 --start-x 50 --start-y 60 --dx 60 >/dev/null 2>&1";
    CHECK_EQUAL(0, std::system(synth.c_str()));
    spit(dir / "take.btn", "f59 press\nf60 release\nf104 press\nf105 release\n");
    const std::string link = dir / "easecam.pty", store_dir = dir / "device-store";
    Child daemon({EASECAM_DAEMON, "--sim", "--realtime", "--frames", frames, "--button", dir / "take.btn", "--link", link,
                  "--store", store_dir, "--stay"},
                 dir / "daemon.out", dir / "daemon.err");
    CHECK(daemon.started());
    CHECK_TRUE_TEXT(wait_for_path(link, 3000), "easecamd made no link");

    auto port = host::open_serial(link, host::PortClaim::kShared);
    CHECK_TRUE_TEXT(static_cast<bool>(port), port ? "" : port.error().message.c_str());
    host::Client client(**port);
    auto hello = client.hello();
    CHECK_TRUE_TEXT(static_cast<bool>(hello), hello ? "" : hello.error().message.c_str());
    CHECK_EQUAL(protocol::kLivePictureVersion, hello->version);
    CHECK(static_cast<bool>(client.subscribe(3000)));
    std::vector<host::LivePictureEvent> pictures;
    const auto start = std::chrono::steady_clock::now();
    const auto renew_every = std::chrono::milliseconds(1000);
    auto renewed = start;
    while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(5000)) {
        if (std::chrono::steady_clock::now() - renewed > renew_every) {
            CHECK(static_cast<bool>(client.subscribe(3000)));
            renewed = std::chrono::steady_clock::now();
        }
        auto e = client.next_live(100);
        CHECK_TRUE_TEXT(static_cast<bool>(e), e ? "" : e.error().message.c_str());
        if (auto p = client.take_picture()) pictures.push_back(std::move(*p));
    }
    (void)client.subscribe(0);

    std::vector<const host::LivePictureEvent*> idle, recorded;
    for (const auto& p : pictures) (p.take_id ? recorded : idle).push_back(&p);
    const std::string summary = std::to_string(idle.size()) + " idle and " + std::to_string(recorded.size()) +
                                " recording pictures; " + slurp(dir / "daemon.err");
    UT_PRINT(("live pictures: " + std::to_string(idle.size()) + " idle, " + std::to_string(recorded.size()) +
              " while recording").c_str());
    CHECK_TRUE_TEXT(idle.size() >= 3, summary.c_str());
    CHECK_TRUE_TEXT(recorded.size() >= 3, summary.c_str());
    // at most one per 250 ms of capture time: 7.5 frames at 30 frames/s (take_picture keeps only
    // the newest, so a gap may be larger, never smaller)
    for (const auto* list : {&idle, &recorded})
        for (std::size_t i = 1; i < list->size(); ++i) {
            CHECK_TRUE_TEXT((*list)[i]->seq > (*list)[i - 1]->seq, "pictures out of order");
            CHECK_TRUE_TEXT((*list)[i]->frame >= (*list)[i - 1]->frame + 7,
                            ("pictures " + std::to_string((*list)[i - 1]->frame) + " and " +
                             std::to_string((*list)[i]->frame) + " are less than 250 ms apart").c_str());
        }
    for (const auto* p : idle) check_picture_is_the_frame(*p, frames, p->frame);

    // the recording pictures against the take the device stored
    const uint32_t take = recorded.front()->take_id;
    for (const auto* p : recorded) CHECK_EQUAL(take, p->take_id);
    const std::string take_frames = store_dir + "/takes/" + store::take_dir_name(take) + "/frames.y4m";
    for (int i = 0; i < 100 && !path_exists(take_frames); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    CHECK_TRUE_TEXT(path_exists(take_frames), ("the take was not stored: " + summary).c_str());
    for (const auto* p : recorded) check_picture_is_the_frame(*p, take_frames, p->frame);
}
