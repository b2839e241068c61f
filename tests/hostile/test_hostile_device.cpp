// Hostile tests (label hostile), the appliance's side: easecamd given special files and
// oversized inputs, settings that cannot work or that discard every take, a reject the link did
// not follow, storage figures that went stale. Each case failed on 2130295 (docs/reliability.md).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/take_store.h"
#include "hostile/hostile_support.h"
#include "protocol/process.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::test;
namespace fs = std::filesystem;

namespace {

constexpr long kMiB = 1024 * 1024;

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// A run of easecamd measured from outside: its peak memory, and whether SIGTERM stopped it.
struct Measured {
    int status = -1;           // exit status, 128 + signal, or -1 when it had to be killed
    bool hung = false;         // still running at the deadline
    bool ignored_term = false; // ... and SIGTERM did not stop it within 2 s either
    long peak_rss_kib = 0;
    std::string err;
};

// Runs argv with stdout and stderr to files. Outside the sanitizers the child's address space is
// capped at 2 GiB, so that the old code's unbounded reads fail instead of filling the machine.
Measured run_measured(const std::vector<std::string>& argv, const std::string& dir, int timeout_ms) {
    Measured m;
    const std::string err_path = dir + "/measured.err";
    const pid_t pid = ::fork();
    if (pid == 0) {
#if !defined(__SANITIZE_ADDRESS__)
        const rlimit cap{2048L * kMiB, 2048L * kMiB};
        ::setrlimit(RLIMIT_AS, &cap);
#endif
        const int in = ::open("/dev/null", O_RDONLY);
        const int out = ::open((dir + "/measured.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(in, 0);
        ::dup2(out, 1);
        ::dup2(err, 2);
        if (::chdir(dir.c_str()) != 0) ::_exit(126);
        std::vector<char*> args;
        for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        ::execv(args[0], args.data());
        ::_exit(127);
    }
    int status = 0;
    rusage usage{};
    const auto wait_for = [&](int ms) {
        for (int waited = 0; waited <= ms; waited += 10) {
            if (::wait4(pid, &status, WNOHANG, &usage) == pid) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return false;
    };
    if (!wait_for(timeout_ms)) {
        m.hung = true;
        ::kill(pid, SIGTERM);
        if (!wait_for(2000)) {
            m.ignored_term = true;
            ::kill(pid, SIGKILL);
            ::wait4(pid, &status, 0, &usage);
        }
    } else {
        m.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    m.peak_rss_kib = usage.ru_maxrss;
    m.err = slurp(err_path);
    return m;
}

std::string describe(const Measured& m) {
    return "status " + std::to_string(m.status) + (m.hung ? ", hung" : "") +
           (m.ignored_term ? ", ignored SIGTERM" : "") + ", peak " + std::to_string(m.peak_rss_kib / 1024) +
           " MiB; stderr: " + m.err.substr(0, 600);
}

bool wait_for_text(const std::string& path, const std::string& text, int timeout_ms) {
    for (int waited = 0; waited < timeout_ms; waited += 50) {
        if (fs::exists(path) && contains(slurp(path), text)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

void render(const std::string& path, const std::string& frames) {
    const std::string cmd = std::string(EASECAM_SYNTH_TOOL) + " -o " + path + " --frames " + frames + " >/dev/null 2>&1";
    CHECK_EQUAL(0, std::system(cmd.c_str()));
}

struct Dir {
    std::unique_ptr<ScratchDir> dir;
    std::string operator/(const std::string& name) const { return *dir / name; }
};

}  // namespace

// ---- defects 7 and 8: special files and oversized inputs --------------------------------------

TEST_GROUP(HostileInputs) {
    Dir d;
    void setup() override { d.dir = std::make_unique<ScratchDir>("easecam-hostile-inputs"); }
    void teardown() override { d.dir.reset(); }
};

// Defect 7: a header-only Y4M (under 40 bytes) claiming 16384x16384 made easecamd allocate 1.09 GB (the
// recorded camera's frame buffers) before it refused the size.
TEST(HostileInputs, AHugeHeaderOnlyRecordingIsRefusedBeforeItsBuffersAreMade) {
    spit(d / "big.y4m", "YUV4MPEG2 W16384 H16384 F30:1 Cmono\n");
    auto m = run_measured({EASECAM_DAEMON, "--sim", "--frames", d / "big.y4m", "--store", d / "S"}, d.dir->path(), 20000);
    CHECK_TRUE_TEXT(m.status == 1, describe(m).c_str());
    CHECK_TRUE_TEXT(contains(m.err, "16384x16384 are larger than this build analyses"), describe(m).c_str());
    CHECK_TRUE_TEXT(m.peak_rss_kib < 128 * 1024, describe(m).c_str());
}

// Defect 8: /dev/zero as the button script grew easecamd to 16.8 GB, a FIFO as --frames or
// --button hung in open() (SIGTERM was blocked by then), /dev/zero as the configuration file
// reached 3.1 GB. Each is refused at once, naming the file.
TEST(HostileInputs, SpecialFilesAsInputsAreRefusedAtOnce) {
    render(d / "g.y4m", "5,10,5");
    const std::string fifo = d / "fifo";
    CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
    struct Case {
        std::vector<std::string> args;
        std::string says;
    };
    const std::string frames = d / "g.y4m", store = d / "S";
    const Case cases[] = {
        {{"--sim", "--frames", frames, "--button", "/dev/zero", "--store", store},
         "'/dev/zero' is a character device, not a regular file"},
        {{"--sim", "--frames", frames, "--button", fifo, "--store", store}, "'" + fifo + "' is a FIFO, not a regular file"},
        {{"--sim", "--frames", fifo, "--store", store}, "'" + fifo + "' is a FIFO, not a regular file"},
        {{"--sim", "-c", "/dev/zero", "--frames", frames, "--store", store},
         "'/dev/zero' is a character device, not a regular file"},
        {{"--sim", "-c", fifo, "--frames", frames, "--store", store}, "'" + fifo + "' is a FIFO, not a regular file"},
        {{"--sim", "--settings", "/dev/zero", "--frames", frames, "--store", store},
         "'/dev/zero' is a character device, not a regular file"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> argv{EASECAM_DAEMON};
        argv.insert(argv.end(), c.args.begin(), c.args.end());
        std::string line;
        for (const auto& a : c.args) line += " " + a;
        auto m = run_measured(argv, d.dir->path(), 10000);
        const std::string what = "easecamd" + line + ": " + describe(m);
        CHECK_TRUE_TEXT(!m.hung && m.status != 0, what.c_str());
        CHECK_TRUE_TEXT(contains(m.err, c.says), what.c_str());
        CHECK_TRUE_TEXT(m.peak_rss_kib < 256 * 1024, what.c_str());
    }
    // A script or configuration past its size limit is refused with the limit named.
    spit(d / "huge.btn", std::string(1100000, '#'));
    auto m = run_measured({EASECAM_DAEMON, "--sim", "--frames", frames, "--button", d / "huge.btn", "--store", store},
                          d.dir->path(), 10000);
    CHECK_TRUE_TEXT(m.status != 0 && contains(m.err, "huge.btn' is larger than"), describe(m).c_str());
    spit(d / "huge.conf", std::string(70000, '#'));
    m = run_measured({EASECAM_DAEMON, "--sim", "-c", d / "huge.conf", "--frames", frames, "--store", store},
                     d.dir->path(), 10000);
    CHECK_TRUE_TEXT(m.status == 2 && contains(m.err, "huge.conf' is larger than"), describe(m).c_str());
}

// ---- defects 9 and 12: values that wrap around, combinations that discard every take ---------

TEST_GROUP(HostileSettings) {
    Dir d;
    void setup() override { d.dir = std::make_unique<ScratchDir>("easecam-hostile-settings"); }
    void teardown() override { d.dir.reset(); }
};

TEST(HostileSettings, AMarkerOutsideTheFrameIsRefusedNotWrappedAround) {
    for (const char* marker : {"16777296,60", "1e30,1e30", "80,481", "641,0"}) {
        auto r = run_command({EASECAM_DAEMON, "--check-config", "--set", std::string("analysis.marker=") + marker},
                             d.dir->path());
        CHECK_TRUE_TEXT(r.status == 2, (std::string(marker) + ": " + r.out + r.err).c_str());
        STRCMP_CONTAINS("analysis.marker must be auto or X,Y in pixels with X from 0 to 640 and Y from 0 to 480",
                        r.err.c_str());
    }
    spit(d / "m.conf", "[analysis]\nmarker = 16777296,60\n");
    auto f = run_command({EASECAM_DAEMON, "--check-config", "-c", d / "m.conf"}, d.dir->path());
    CHECK_EQUAL_TEXT(2, f.status, f.out.c_str());
    STRCMP_CONTAINS((d / "m.conf" + ":2: analysis.marker must be auto or X,Y").c_str(), f.err.c_str());
    // in the frame (160x120 by default): kept as given
    auto ok = run_command({EASECAM_DAEMON, "--check-config", "--set", "analysis.marker=150.5,100"}, d.dir->path());
    CHECK_EQUAL_TEXT(0, ok.status, ok.err.c_str());
    CHECK_EQUAL(std::string("150.5,100"), nlohmann::json::parse(ok.out)["analysis.marker"].get<std::string>());
}

TEST(HostileSettings, SettingsThatDiscardEveryTakeAreRefused) {
    auto r = run_command({EASECAM_DAEMON, "--check-config", "--set", "take.max_seconds=1", "--set", "take.min_frames=31"},
                         d.dir->path());
    CHECK_EQUAL_TEXT(2, r.status, r.out.c_str());
    STRCMP_CONTAINS("take.max_seconds = 1 stops a take at 30 frames (camera.fps = 30), fewer than take.min_frames = 31",
                    r.err.c_str());
    spit(d / "t.conf", "[take]\nmax_seconds = 1\nmin_frames = 31\n");
    auto f = run_command({EASECAM_DAEMON, "--check-config", "-c", d / "t.conf"}, d.dir->path());
    CHECK_EQUAL_TEXT(2, f.status, f.out.c_str());
    STRCMP_CONTAINS("every take would be discarded as too short", f.err.c_str());
    // the longest take still long enough is fine
    auto ok = run_command({EASECAM_DAEMON, "--check-config", "--set", "take.max_seconds=1", "--set", "take.min_frames=30"},
                          d.dir->path());
    CHECK_EQUAL_TEXT(0, ok.status, ok.err.c_str());
}

// Over the link: the same refusals (9, 12), and a button backend that cannot be opened is not
// stored (5: `config set button.backend gpio` made every later start exit 1).
TEST(HostileSettings, ConfigSetRefusesWhatCannotWork) {
    render(d / "g.y4m", "5,10,5");
    const std::string link = d / "p", store = d / "S", settings = d / "easecamd-settings.conf";
    {
        Child daemon({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--link", link, "--store", store, "--stay"},
                     d / "daemon.out", d / "daemon.err");
        CHECK_TRUE_TEXT(wait_for(link, 10000), "easecamd made no link");
        const auto set = [&](const std::string& key, const std::string& value) {
            return run_command(host_tool({"config", "set", key, value, "--port", link}), d.dir->path());
        };
        auto marker = set("analysis.marker", "16777296,60");
        CHECK_TRUE_TEXT(marker.status != 0, marker.out.c_str());
        STRCMP_CONTAINS("X from 0 to 640", marker.err.c_str());

        auto min = set("take.min_frames", "31");
        CHECK_EQUAL_TEXT(0, min.status, min.err.c_str());
        auto max = set("take.max_seconds", "1");
        CHECK_TRUE_TEXT(max.status != 0, max.out.c_str());
        STRCMP_CONTAINS("take.max_seconds = 1", max.err.c_str());
        STRCMP_CONTAINS("take.min_frames = 31", max.err.c_str());

        auto gpio = set("button.backend", "gpio");
        if (!fs::exists("/dev/gpiochip0")) {  // no GPIO here: the line cannot be had
            CHECK_TRUE_TEXT(gpio.status != 0, gpio.out.c_str());
            STRCMP_CONTAINS("button.backend = gpio would stop easecamd from starting", gpio.err.c_str());
        }
        const std::string saved = slurp(settings);
        CHECK_TRUE_TEXT(!contains(saved, "16777296") && !contains(saved, "max_seconds"), saved.c_str());
        CHECK_TRUE_TEXT(gpio.status == 0 || !contains(saved, "gpio"), saved.c_str());
    }
    // whatever was stored, the next start works
    auto again = run_command({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--store", store}, d.dir->path());
    CHECK_EQUAL_TEXT(0, again.status, again.err.c_str());
}

// Defect 5, the second half: a stored setting that fails at start (here written by hand, as an
// older firmware or a vanished GPIO chip leaves it) no longer bricks the appliance: it starts with
// the last working settings and says so in the log, on the LED and in `info`.
TEST(HostileSettings, AStoredSettingThatFailsAtStartFallsBackToTheLastWorkingOnes) {
    render(d / "g.y4m", "15,40,15");
    spit(d / "t.btn", "f2 press\nf3 release\nf30 press\nf31 release\n");
    const std::string link = d / "p", store = d / "S", settings = d / "easecamd-settings.conf";
    spit(settings, "[take]\nmin_frames = 12\n");
    auto first = run_command({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--button", d / "t.btn", "--store", store},
                             d.dir->path());
    CHECK_EQUAL_TEXT(0, first.status, first.err.c_str());
    CHECK_TRUE_TEXT(fs::exists(settings + ".last-good"), "no last working settings kept after a good start");

    spit(settings, "[take]\nmin_frames = 12\n\n[button]\nbackend = gpio\nline = 1000\n");
    auto second = run_command({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--button", d / "t.btn", "--store",
                               store, "--log-level", "debug"},
                              d.dir->path());
    CHECK_EQUAL_TEXT(0, second.status, second.err.c_str());
    STRCMP_CONTAINS("started with the last working settings", second.err.c_str());
    STRCMP_CONTAINS("button.backend = gpio", second.err.c_str());
    STRCMP_CONTAINS("led: settings-fallback", second.err.c_str());
    CHECK_TRUE_TEXT(fs::exists(store + "/takes/take-000002/MANIFEST"), second.err.c_str());  // it still records
    STRCMP_CONTAINS("backend = gpio", slurp(settings).c_str());  // the saved file is left as it was

    Child daemon({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--link", link, "--store", store, "--stay"},
                 d / "daemon.out", d / "daemon.err");
    CHECK_TRUE_TEXT(wait_for(link, 10000), "easecamd made no link (it did not start)");
    auto info = run_command(host_tool({"info", "--port", link}), d.dir->path());
    CHECK_EQUAL_TEXT(0, info.status, info.err.c_str());
    STRCMP_CONTAINS("[saved gpio failed at start: easecamd runs the last working settings]", info.out.c_str());
    auto get = run_command(host_tool({"config", "get", "take.min_frames", "--port", link}), d.dir->path());
    STRCMP_EQUAL("12\n", get.out.c_str());  // the last working settings, not the defaults
}

// ---- defects 4 and 11: what the link serves follows the store ---------------------------------

TEST_GROUP(HostileLink) {
    Dir d;
    void setup() override { d.dir = std::make_unique<ScratchDir>("easecam-hostile-link"); }
    void teardown() override { d.dir.reset(); }
};

// Defect 4: after a long-press reject the link kept serving the take's old analysis.json (size
// and CRC, or the old bytes through a cached descriptor), and `list` did not show it rejected.
TEST(HostileLink, ALongPressRejectIsServedAtOnce) {
    render(d / "g.y4m", "100,55,100");  // 255 frames
    spit(d / "r.btn", "f2 press\nf3 release\nf80 press\nf81 release\nf100 press\nf160 release\n");
    const std::string link = d / "p", store = d / "S";
    Child daemon({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--button", d / "r.btn", "--link", link, "--store",
                  store, "--stay"},
                 d / "daemon.out", d / "daemon.err");
    CHECK_TRUE_TEXT(wait_for_text(d / "daemon.err", "camera: end of recording", 60000), slurp(d / "daemon.err").c_str());
    STRCMP_CONTAINS("take 1: marked rejected", slurp(d / "daemon.err").c_str());
    auto list = run_command(host_tool({"list", "--json", "--port", link, "-o", d / "L"}), d.dir->path());
    CHECK_EQUAL_TEXT(0, list.status, list.err.c_str());
    auto rows = nlohmann::json::parse(list.out);
    CHECK_EQUAL(1u, rows.size());
    CHECK_TRUE_TEXT(rows[0]["rejected"].get<bool>(), list.out.c_str());
    auto pull = run_command(host_tool({"pull", "--all", "--port", link, "-o", d / "L"}), d.dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    STRCMP_CONTAINS("\"rejected\":true", slurp(d / "L/takes/take-000001/analysis.json").c_str());
}

// ... and a library that held the take before the reject gets the new flag on its next pull.
TEST(HostileLink, ALibraryCopyFollowsTheReject) {
    render(d / "g.y4m", "15,40,15");
    spit(d / "t.btn", "f2 press\nf3 release\nf30 press\nf31 release\n");
    const std::string link = d / "p", store = d / "S", fifo = d / "button.fifo";
    auto first = run_command({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--button", d / "t.btn", "--store", store},
                             d.dir->path());
    CHECK_EQUAL_TEXT(0, first.status, first.err.c_str());
    Child daemon({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--button-fifo", fifo, "--link", link, "--store",
                  store, "--stay"},
                 d / "daemon.out", d / "daemon.err");
    CHECK_TRUE_TEXT(wait_for_text(d / "daemon.err", "camera: end of recording", 30000), slurp(d / "daemon.err").c_str());
    auto pull = run_command(host_tool({"pull", "--port", link, "-o", d / "L"}), d.dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    STRCMP_CONTAINS("\"rejected\":false", slurp(d / "L/takes/take-000001/analysis.json").c_str());

    {  // the designer holds the button: the last take is rejected
        const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
        CHECK(fd >= 0);
        const char hold[] = "hold 2\n";
        CHECK_EQUAL(static_cast<ssize_t>(sizeof hold - 1), ::write(fd, hold, sizeof hold - 1));
        ::close(fd);
    }
    CHECK_TRUE_TEXT(wait_for_text(d / "daemon.err", "take 1: marked rejected", 10000), slurp(d / "daemon.err").c_str());
    auto list = run_command(host_tool({"list", "--json", "--port", link, "-o", d / "L"}), d.dir->path());
    CHECK_EQUAL_TEXT(0, list.status, list.err.c_str());
    CHECK_TRUE_TEXT(nlohmann::json::parse(list.out)[0]["rejected"].get<bool>(), list.out.c_str());
    auto again = run_command(host_tool({"pull", "--port", link, "-o", d / "L"}), d.dir->path());
    CHECK_EQUAL_TEXT(0, again.status, again.err.c_str());
    STRCMP_CONTAINS("\"rejected\":true", slurp(d / "L/takes/take-000001/analysis.json").c_str());
    auto third = run_command(host_tool({"pull", "--port", link, "-o", d / "L"}), d.dir->path());
    STRCMP_CONTAINS("0 pulled", third.out.c_str());
}

// Defect 11: `info` showed the free space of the last catalogue refresh (6.3 MB free while the
// device itself had just refused a take: storage full). Now it is the store's figure at the time.
TEST(HostileLink, InfoShowsTheStorageAsItIsNow) {
    render(d / "g.y4m", "5,10,5");
    const std::string link = d / "p", store = d / "S";
    Child daemon({EASECAM_DAEMON, "--sim", "--frames", d / "g.y4m", "--link", link, "--store", store, "--stay"},
                 d / "daemon.out", d / "daemon.err");
    CHECK_TRUE_TEXT(wait_for(link, 10000), "easecamd made no link");
    const auto free_bytes = [&] {
        auto info = run_command(host_tool({"info", "--json", "--port", link}), d.dir->path());
        CHECK_EQUAL_TEXT(0, info.status, info.err.c_str());
        return nlohmann::json::parse(info.out)["storage_free_bytes"].get<long long>();
    };
    const long long before = free_bytes();
    if (before < 512 * kMiB) {  // the figure cannot drop by 256 MiB here
        UT_PRINT(("skipped: only " + std::to_string(before / kMiB) + " MiB free beside the store").c_str());
        return;
    }
    {  // something else fills the store's filesystem by 256 MiB
        const int fd = ::open((d / "filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        CHECK(fd >= 0);
        CHECK_EQUAL(0, ::posix_fallocate(fd, 0, 256 * kMiB));
        ::fsync(fd);
        ::close(fd);
    }
    const long long after = free_bytes();
    fs::remove(d / "filler");
    const std::string figures = std::to_string(before) + " -> " + std::to_string(after);
    CHECK_TRUE_TEXT(before - after > 192 * kMiB, figures.c_str());
}

// ---- the store's creation, killed ---------------------------------------------------------------

TEST_GROUP(HostileStore) {
    Dir d;
    void setup() override { d.dir = std::make_unique<ScratchDir>("easecam-hostile-store"); }
    void teardown() override { d.dir.reset(); }
};

// Found by the random SIGKILLs (faults preset): easecamd killed while it created a new store,
// after the STORE marker's temp file and before its rename, left a folder that the check for a
// foreign folder (defect 1) refused for ever: "not an easecam take store ... it holds STORE.tmp".
TEST(HostileStore, AStoreWhoseCreationWasKilledBeforeItsMarkerIsCompleted) {
    const std::string root = d / "store";
    for (const char* sub : {"takes", "tmp", "trash"}) fs::create_directories(root + "/" + sub);
    spit(root + "/LOCK", "");
    spit(root + "/STORE.tmp", "easecam-take-store 1\n");
    auto s = easecam::store::TakeStore::open(root, {});
    CHECK_TRUE_TEXT(s.ok(), s.ok() ? "" : s.error().message.c_str());
    CHECK(fs::exists(root + "/STORE"));
}
