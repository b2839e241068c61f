// The Y4M reader and writer (common/): round trips, the luma of every accepted layout, random
// access, and a clear message for every malformed file. Files live in a mkdtemp directory that
// each test removes.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "easecam/common/y4m.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::media;

namespace {

class TempDir {
public:
    TempDir() {
        std::string pattern = (std::filesystem::temp_directory_path() / "easecam-y4m-XXXXXX").string();
        if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
    }
    ~TempDir() {
        std::error_code ec;
        if (!path_.empty()) std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string file(const std::string& name) const { return path_ + "/" + name; }
    bool ok() const { return !path_.empty(); }

private:
    std::string path_;
};

void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
}

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> pattern(int w, int h, int frame) {
    std::vector<uint8_t> v(std::size_t(w) * h);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = uint8_t((i * 7 + std::size_t(frame) * 31) & 0xff);
    return v;
}

// A new file at `path` holding `frames` frames of pattern().
void write_patterns(const std::string& path, const Y4mInfo& info, int frames, bool sync = false) {
    auto w = Y4mWriter::create(path, info);
    CHECK_TRUE(w.ok());
    for (int f = 0; f < frames; ++f) CHECK_TRUE(w->write_frame(pattern(info.width, info.height, f)).ok());
    CHECK_TRUE(w->close(sync).ok());
}

std::string as_string(const std::vector<uint8_t>& v) { return {v.begin(), v.end()}; }

// A hand-made file: header line, then frames of luma `pattern` and `chroma` bytes of 200.
std::string make_file(const std::string& header, int w, int h, int frames, std::size_t chroma,
                      const std::string& frame_line = "FRAME") {
    std::string s = header + "\n";
    for (int f = 0; f < frames; ++f)
        s += frame_line + "\n" + as_string(pattern(w, h, f)) + std::string(chroma, char(200));
    return s;
}

// Opening `contents` fails with a message that contains `expected` and names the file.
void check_open_fails(const TempDir& dir, const std::string& contents, const char* expected) {
    const std::string path = dir.file("bad.y4m");
    write_bytes(path, contents);
    auto r = Y4mReader::open(path);
    CHECK_FALSE(r.ok());
    STRCMP_CONTAINS(expected, r.error().message.c_str());
    STRCMP_CONTAINS(path.c_str(), r.error().message.c_str());
}

// The first failing read of `contents` (after `good` good frames) says `expected`.
void check_read_fails(const TempDir& dir, const std::string& contents, int good, const char* expected) {
    const std::string path = dir.file("bad.y4m");
    write_bytes(path, contents);
    auto r = Y4mReader::open(path);
    CHECK_TRUE(r.ok());
    std::vector<uint8_t> luma(r->info().luma_bytes());
    for (int i = 0; i < good; ++i) {
        auto got = r->read_frame(luma);
        CHECK_TRUE(got.ok() && got.value());
    }
    auto got = r->read_frame(luma);
    CHECK_FALSE(got.ok());
    STRCMP_CONTAINS(expected, got.error().message.c_str());
    STRCMP_CONTAINS(path.c_str(), got.error().message.c_str());
}

}  // namespace

TEST_GROUP(Y4m) {
    TempDir* dir = nullptr;
    void setup() override {
        dir = new TempDir;
        CHECK_TRUE(dir->ok());
    }
    void teardown() override { delete dir; }
};

TEST(Y4m, MonoRoundTrip) {
    const std::string path = dir->file("mono.y4m");
    Y4mInfo info;
    info.width = 7;
    info.height = 5;
    info.fps_num = 30000;
    info.fps_den = 1001;
    info.chroma = Chroma::kMono;
    write_patterns(path, info, 3, /*sync=*/true);
    STRCMP_CONTAINS("YUV4MPEG2 W7 H5 F30000:1001", read_bytes(path).c_str());
    auto r = Y4mReader::open(path);
    CHECK_TRUE(r.ok());
    CHECK_EQUAL(7, r->info().width);
    CHECK_EQUAL(5, r->info().height);
    CHECK(r->info().chroma == Chroma::kMono);
    DOUBLES_EQUAL(29.97, r->info().fps(), 0.001);
    auto count = r->count_frames();
    CHECK_TRUE(count.ok());
    CHECK_EQUAL(3, count.value());
    std::vector<uint8_t> luma(35);
    for (int f = 0; f < 3; ++f) {
        auto got = r->read_frame(luma);
        CHECK_TRUE(got.ok() && got.value());
        CHECK(luma == pattern(7, 5, f));
    }
    auto end = r->read_frame(luma);
    CHECK_TRUE(end.ok());
    CHECK_FALSE(end.value());
}

TEST(Y4m, Yuv420RoundTripWithOddSizeAndNeutralChroma) {
    const std::string path = dir->file("c420.y4m");
    Y4mInfo info;
    info.width = 9;
    info.height = 7;
    info.chroma = Chroma::k420;
    write_patterns(path, info, 4);
    const std::string bytes = read_bytes(path);
    const std::size_t header = bytes.find('\n') + 1;
    const std::size_t chroma = 2 * 5 * 4;  // two 5x4 planes
    CHECK_EQUAL(header + 4 * (6 + 63 + chroma), bytes.size());
    CHECK_EQUAL(std::string(chroma, char(128)), bytes.substr(header + 6 + 63, chroma));
    auto r = Y4mReader::open(path);
    CHECK_TRUE(r.ok());
    CHECK(r->info().chroma == Chroma::k420);
    STRCMP_EQUAL("420jpeg", r->info().chroma_tag.c_str());
    std::vector<uint8_t> luma(63);
    for (int f = 0; f < 4; ++f) {
        auto got = r->read_frame(luma);
        CHECK_TRUE(got.ok() && got.value());
        CHECK(luma == pattern(9, 7, f));
    }
}

TEST(Y4m, LumaOfEveryAcceptedLayout) {
    struct Case { const char* tag; std::size_t chroma; Chroma kind; };
    const int w = 9, h = 4;
    for (const Case c : {Case{" C422", 2 * 5 * 4, Chroma::k422}, Case{" C444", 2 * 36, Chroma::k444},
                         Case{" C444alpha", 3 * 36, Chroma::k444Alpha},
                         Case{" C420mpeg2 XYSCSS=420MPEG2", 2 * 5 * 2, Chroma::k420},
                         Case{" C420paldv", 2 * 5 * 2, Chroma::k420},
                         Case{"", 2 * 5 * 2, Chroma::k420},  // no C tag: 420jpeg
                         Case{" Cmono", 0, Chroma::kMono}}) {
        const std::string path = dir->file("layout.y4m");
        write_bytes(path, make_file(std::string("YUV4MPEG2 W9 H4 F25:1 Ip A1:1") + c.tag, w, h, 3, c.chroma));
        auto src = Y4mFileSource::open(path);
        CHECK_TRUE(src.ok());
        CHECK(src->info().chroma == c.kind);
        CHECK_EQUAL(3, src->frame_count());
        for (int f : {2, 0, 1}) {
            easecam::algo::GrayFrame g{};
            CHECK_TRUE(src->frame(f, g).is_ok());
            CHECK_EQUAL(w, g.width);
            CHECK_EQUAL(h, g.height);
            CHECK(std::vector<uint8_t>(g.data, g.data + w * h) == pattern(w, h, f));
        }
    }
}

TEST(Y4m, FrameLinesWithParametersReadSequentially) {
    const std::string path = dir->file("params.y4m");
    write_bytes(path, make_file("YUV4MPEG2 W4 H4 F30:1 Cmono", 4, 4, 2, 0, "FRAME Ixyz"));
    auto r = Y4mReader::open(path);
    CHECK_TRUE(r.ok());
    std::vector<uint8_t> luma(16);
    for (int f = 0; f < 2; ++f) {
        auto got = r->read_frame(luma);
        CHECK_TRUE(got.ok() && got.value());
        CHECK(luma == pattern(4, 4, f));
    }
    // ...but they cannot be counted from the file size.
    auto count = r->count_frames();
    CHECK_FALSE(count.ok());
    STRCMP_CONTAINS("not a whole number of frames", count.error().message.c_str());
}

TEST(Y4m, FileSourceRandomAccess) {
    const std::string path = dir->file("random.y4m");
    write_bytes(path, make_file("YUV4MPEG2 W6 H3 F30:1 C420jpeg", 6, 3, 10, 2 * 3 * 2));
    auto src = Y4mFileSource::open(path);
    CHECK_TRUE(src.ok());
    CHECK_EQUAL(10, src->frame_count());
    for (int f : {7, 2, 2, 9, 0, 3, 4, 5}) {
        easecam::algo::GrayFrame g{};
        CHECK_TRUE(src->frame(f, g).is_ok());
        CHECK(std::vector<uint8_t>(g.data, g.data + 18) == pattern(6, 3, f));
    }
    easecam::algo::GrayFrame g{};
    CHECK_FALSE(src->frame(10, g).is_ok());
    STRCMP_CONTAINS("out of range", src->last_error().c_str());
    CHECK_FALSE(src->frame(-1, g).is_ok());
}

TEST(Y4m, FileSourceGivesTheSameErrorTwiceAndRecovers) {
    const std::string path = dir->file("corrupt.y4m");
    std::string bytes = make_file("YUV4MPEG2 W4 H4 F30:1 Cmono", 4, 4, 3, 0);
    const std::size_t second = bytes.find("FRAME", bytes.find("FRAME") + 1);
    bytes[second + 4] = 'X';  // "FRAMX": same size, so the frame count still works
    write_bytes(path, bytes);
    auto src = Y4mFileSource::open(path);
    CHECK_TRUE(src.ok());
    easecam::algo::GrayFrame g{};
    for (int attempt = 0; attempt < 2; ++attempt) {
        CHECK_FALSE(src->frame(1, g).is_ok());
        STRCMP_CONTAINS("frame 1 does not start with a FRAME line", src->last_error().c_str());
    }
    CHECK_TRUE(src->frame(2, g).is_ok());
    CHECK(std::vector<uint8_t>(g.data, g.data + 16) == pattern(4, 4, 2));
    CHECK_TRUE(src->frame(0, g).is_ok());
    CHECK(std::vector<uint8_t>(g.data, g.data + 16) == pattern(4, 4, 0));
}

TEST(Y4m, ReadsFromAPipe) {
    const std::string path = dir->file("fifo.y4m");
    CHECK_EQUAL(0, mkfifo(path.c_str(), 0600));
    const std::string bytes = make_file("YUV4MPEG2 W5 H3 F30:1 C444", 5, 3, 4, 2 * 15);
    std::thread writer([&] { write_bytes(path, bytes); });
    auto r = Y4mReader::open(path);
    CHECK_TRUE(r.ok());
    std::vector<uint8_t> luma(15);
    int frames = 0;
    for (;;) {
        auto got = r->read_frame(luma);
        CHECK_TRUE(got.ok());
        if (!got.value()) break;
        CHECK(luma == pattern(5, 3, frames));
        ++frames;
    }
    writer.join();
    CHECK_EQUAL(4, frames);
}

TEST(Y4m, ClearMessagesForBadHeaders) {
    check_open_fails(*dir, "hello world\n", "is not a Y4M file");
    check_open_fails(*dir, "YUV4MPEG2X W4 H4\n", "is not a Y4M file");
    check_open_fails(*dir, "YUV4MPEG2 H4 F30:1\n", "lacks W or H");
    check_open_fails(*dir, "YUV4MPEG2 W4 F30:1\n", "lacks W or H");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 F30\n", "bad frame rate '30'");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 F30:0\n", "bad frame rate '30:0'");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 Fx:1\n", "bad frame rate 'x:1'");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 It\n", "is interlaced (It)");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 Im\n", "is interlaced (Im)");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 C420p10\n", "unsupported colour space C420p10");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 Cmono16\n", "unsupported colour space Cmono16");
    check_open_fails(*dir, "YUV4MPEG2 Wabc H4\n", "bad width 'abc'");
    check_open_fails(*dir, "", "is empty");
    // Zero-byte frames.
    check_open_fails(*dir, "YUV4MPEG2 W0 H4\n", "bad width '0'");
    check_open_fails(*dir, "YUV4MPEG2 W4 H0\n", "bad height '0'");
    check_open_fails(*dir, "YUV4MPEG2 W4 H4 " + std::string(5000, 'X') + "\n", "header line too long");
}

TEST(Y4m, ClearMessagesForBadFrames) {
    const std::string mono = "YUV4MPEG2 W4 H4 F30:1 Cmono";
    // Truncated last frame: in the luma, and (4:2:0) in the chroma.
    std::string cut = make_file(mono, 4, 4, 3, 0);
    check_read_fails(*dir, cut.substr(0, cut.size() - 5), 2, "frame 2 is truncated");
    std::string cut420 = make_file("YUV4MPEG2 W4 H4 F30:1 C420jpeg", 4, 4, 2, 8);
    check_read_fails(*dir, cut420.substr(0, cut420.size() - 3), 1, "frame 1 is truncated");
    check_read_fails(*dir, cut.substr(0, cut.size() - 16 - 3), 2, "frame 2 does not start with a FRAME line");
    // Bad FRAME lines.
    check_read_fails(*dir, make_file(mono, 4, 4, 1, 0, "FRAMX"), 0, "frame 0 does not start with a FRAME line");
    check_read_fails(*dir, make_file(mono, 4, 4, 1, 0, "FRAMES"), 0, "frame 0 does not start with a FRAME line");
    check_read_fails(*dir, mono + "\n" + std::string(40, 'a'), 0, "frame 0 does not start with a FRAME line");
    // A truncated file cannot be opened as a frame source (its size says so up front).
    const std::string path = dir->file("cut.y4m");
    write_bytes(path, cut.substr(0, cut.size() - 5));
    auto src = Y4mFileSource::open(path);
    CHECK_FALSE(src.ok());
    STRCMP_CONTAINS("not a whole number of frames", src.error().message.c_str());
}

TEST(Y4m, HeaderWithoutFramesIsAnEmptyTake) {
    const std::string path = dir->file("noframes.y4m");
    write_bytes(path, "YUV4MPEG2 W4 H4 F30:1 Cmono\n");
    auto r = Y4mReader::open(path);
    CHECK_TRUE(r.ok());
    std::vector<uint8_t> luma(16);
    auto got = r->read_frame(luma);
    CHECK_TRUE(got.ok());
    CHECK_FALSE(got.value());
    auto count = r->count_frames();
    CHECK_TRUE(count.ok());
    CHECK_EQUAL(0, count.value());
}

TEST(Y4m, ClearMessagesForFilesystemErrors) {
    auto missing = Y4mReader::open(dir->file("nope.y4m"));
    CHECK_FALSE(missing.ok());
    STRCMP_CONTAINS("cannot open", missing.error().message.c_str());
    STRCMP_CONTAINS("No such file", missing.error().message.c_str());
    const std::string sub = dir->file("subdir");
    CHECK_EQUAL(0, mkdir(sub.c_str(), 0700));
    auto directory = Y4mReader::open(sub);
    CHECK_FALSE(directory.ok());
    STRCMP_CONTAINS("cannot read", directory.error().message.c_str());

    Y4mInfo info;
    info.width = 4;
    info.height = 4;
    info.chroma = Chroma::kMono;
    auto nowhere = Y4mWriter::create(dir->file("no/such/dir.y4m"), info);
    CHECK_FALSE(nowhere.ok());
    STRCMP_CONTAINS("cannot create", nowhere.error().message.c_str());
    Y4mInfo c422 = info;
    c422.chroma = Chroma::k422;
    CHECK_FALSE(Y4mWriter::create(dir->file("c422.y4m"), c422).ok());
    Y4mInfo zero = info;
    zero.width = 0;
    CHECK_FALSE(Y4mWriter::create(dir->file("zero.y4m"), zero).ok());
    auto w = Y4mWriter::create(dir->file("ok.y4m"), info);
    CHECK_TRUE(w.ok());
    auto wrong = w->write_frame(std::vector<uint8_t>(15));
    CHECK_FALSE(wrong.ok());
    STRCMP_CONTAINS("wrong size", wrong.error().message.c_str());
    CHECK_TRUE(w->close().ok());

    auto r = Y4mReader::open(dir->file("ok.y4m"));
    CHECK_TRUE(r.ok());
    std::vector<uint8_t> small(3);
    auto got = r->read_frame(small);
    CHECK_FALSE(got.ok());
    STRCMP_CONTAINS("buffer smaller", got.error().message.c_str());
}
