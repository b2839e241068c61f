// Soak: easecamd records >= 1000 takes in one run (an accelerated simulation: tiny recorded frames
// played at full speed, a scripted button), while a host pulls and deletes takes as they come,
// as an operator syncing and clearing the device would: over the protocol (the device's
// LinkServer and take catalogue on the daemon's store, the host's Client and TakeLibrary::pull,
// joined by an in-process link). Memory (VmRSS, VmHWM), open file descriptors and the CPU time
// per take are sampled every 100 takes and must stay flat. EASECAM_SOAK_TAKES sets the number
// of takes (docs/reliability.md has a long run).
#include <dirent.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "faults/fault_support.h"
#include "link_client.h"
#include "link_server.h"
#include "protocol/memory_link.h"
#include "support/scratch_dir.h"
#include "take_catalog.h"
#include "take_library.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::faults;

namespace {

long status_kb(const char* key) {
    std::ifstream status("/proc/self/status");
    std::string k;
    long v = -1;
    while (status >> k) {
        if (k == key) {
            status >> v;
            return v;
        }
        status.ignore(4096, '\n');
    }
    return -1;
}

int open_fds() {
    int n = 0;
    if (DIR* d = ::opendir("/proc/self/fd")) {
        while (const dirent* e = ::readdir(d))
            if (e->d_name[0] != '.') ++n;
        ::closedir(d);
        --n;  // the directory stream itself
    }
    return n;
}

double now_s() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

// CPU time of the whole process: unlike wall time, not inflated by other work on the machine.
double cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Sample {
    int takes;
    long rss_kb, hwm_kb;
    int fds;
    double take_ms;      // median wall time per take over the interval
    double take_cpu_ms;  // median CPU time per take over the interval
    std::size_t in_store;
    std::size_t in_library;
};

// What the device's link needs of the firmware besides the store: its state, and nothing to
// configure or record (the soak's button does that).
class SoakControl final : public firmware::LinkControl {
public:
    const firmware::Daemon* daemon = nullptr;
    protocol::DeviceState state() const override {
        return daemon->status().state == firmware::State::kIdle ? protocol::DeviceState::kIdle
                                                                : protocol::DeviceState::kRecording;
    }
    uint32_t active_take() const override { return 0; }
    uint16_t config_count() const override { return 0; }
    protocol::ConfigEntry config_entry(uint16_t) const override { return {}; }
    protocol::ErrorCode config_set(std::string_view, std::string_view, protocol::ConfigApplies&,
                                   firmware::ErrorText& why) override {
        why.set("not in the soak");
        return protocol::ErrorCode::kInvalidState;
    }
    protocol::ErrorCode record(protocol::RecordAction, uint32_t&, firmware::ErrorText& why) override {
        why.set("not in the soak");
        return protocol::ErrorCode::kInvalidState;
    }
};

// After every frame: notices each stored take, and acts as the host does: pulls it over the
// link (every file, every checksum) and deletes all but the newest few on the device.
class Host final : public firmware::FrameProbe {
public:
    firmware::Daemon* daemon = nullptr;
    std::string library_dir;
    int stored = 0, pulled = 0, deleted = 0;
    uint64_t link_requests = 0, link_bytes = 0;
    std::string problems;
    std::vector<Sample> samples;
    std::vector<double> interval, interval_cpu;
    double last_store_s = 0, last_store_cpu_s = 0;

    void before_frame() override {}
    void after_frame(firmware::State, firmware::State, int32_t) override {
        const store::TakeId last = daemon->status().last_take;
        if (last == seen_) return;
        seen_ = last;
        ++stored;
        const double t = now_s(), c = cpu_s();
        if (last_store_s > 0) {
            interval.push_back((t - last_store_s) * 1000);
            interval_cpu.push_back((c - last_store_cpu_s) * 1000);
        }
        last_store_s = t;
        last_store_cpu_s = c;
        if (!link_) connect();
        // The device side notices the new take (as easecamd does on each stored take).
        if (Status r = catalog_->refresh(); !r) problems += r.error().message + "\n";
        host::Client client(*link_, options());
        host::PullOptions o;
        o.frames = true;
        o.include_rejected = true;
        auto report = library_->pull(client, o);
        if (!report) problems += "pull: " + report.error().message + "\n";
        else {
            pulled += static_cast<int>(report->pulled.size());
            link_bytes += report->bytes;
            if (report->pulled.size() != 1 || report->pulled[0] != last)
                problems += "pull after take " + std::to_string(last) + " fetched " +
                            std::to_string(report->pulled.size()) + " takes\n";
        }
        auto rows = client.list_takes();
        if (!rows) problems += "list: " + rows.error().message + "\n";
        else
            for (std::size_t i = 0; i + 8 < rows->size(); ++i) {
                if (Status r = client.delete_take((*rows)[i].id()); !r) problems += "rm: " + r.error().message + "\n";
                else ++deleted;
            }
        link_requests += client.counters().requests;
        if (stored % 100 == 0) {
            store::TakeStore* s = daemon->store();
            samples.push_back({stored, status_kb("VmRSS:"), status_kb("VmHWM:"), open_fds(), median(interval),
                               median(interval_cpu), s->list() ? s->list()->size() : 0, library_takes()});
            interval.clear();
            interval_cpu.clear();
        }
    }

private:
    static host::ClientOptions options() {
        host::ClientOptions o;
        o.timeout_ms = 5;  // the in-process link answers at once: a timeout only means "lost"
        o.slow_timeout_ms = 10;
        o.first_request_id = 1;
        return o;
    }
    void connect() {
        control_.daemon = daemon;
        catalog_ = std::make_unique<firmware::StoreCatalog>(*daemon->store());
        link_ = std::make_unique<test::MemoryLink>();
        server_ = std::make_unique<firmware::LinkServer>(firmware::DeviceIdentity{"soak", "soak-1", "easecam-sim"},
                                                         control_, *catalog_, link_->sink());
        link_->attach(*server_);
        auto lib = host::TakeLibrary::open(library_dir);
        if (!lib) problems += lib.error().message + "\n";
        else library_ = std::make_unique<host::TakeLibrary>(std::move(lib.value()));
    }
    std::size_t library_takes() const {
        std::size_t n = 0;
        if (DIR* d = ::opendir((library_dir + "/takes").c_str())) {
            while (const dirent* e = ::readdir(d))
                if (e->d_name[0] != '.') ++n;
            ::closedir(d);
        }
        return n;
    }

    store::TakeId seen_ = 0;
    SoakControl control_;
    std::unique_ptr<firmware::StoreCatalog> catalog_;
    std::unique_ptr<test::MemoryLink> link_;
    std::unique_ptr<firmware::LinkServer> server_;
    std::unique_ptr<host::TakeLibrary> library_;
};

}  // namespace

TEST_GROUP(Soak){};

TEST(Soak, ThousandTakesWithPullsAndDeletesStayFlat) {
    const char* env = std::getenv("EASECAM_SOAK_TAKES");
    const int takes = std::max(200, env && *env ? std::atoi(env) : 1000);
    // In memory (/dev/shm) unless TMPDIR says where: the soak looks for growth in easecam, and
    // 20 fsyncs a take on a shared disk would make it a disk benchmark (TMPDIR=/var/tmp soaks on disk).
    const char* tmpdir = std::getenv("TMPDIR");
    if ((!tmpdir || !*tmpdir) && ::access("/dev/shm", W_OK) == 0) ::setenv("TMPDIR", "/dev/shm", 1);
    test::ScratchDir dir("easecam-soak");
    UT_PRINT(("soak folder: " + dir.path()).c_str());
    const std::string y4m = dir / "g.y4m";
    const int file_frames = write_gestures(y4m, 32, 24, 4, 4, 8, 4);  // 64 frames
    CHECK_EQUAL(64, file_frames);
    // A take every 16 frames: pressed, 10 frames recorded, pressed again.
    std::string script;
    for (int i = 0; i < takes; ++i) {
        const int f = 16 * i;
        script += "f" + std::to_string(f) + " press\nf" + std::to_string(f + 1) + " release\nf" +
                  std::to_string(f + 12) + " press\nf" + std::to_string(f + 13) + " release\n";
    }
    test::spit(dir / "soak.btn", script);
    const int loops = (16 * takes + 16) / file_frames + 1;

    Host host;
    host.library_dir = dir / "library";
    firmware::RunOptions run;
    run.sim = true;
    run.probe = &host;
    run.camera_factory = troubled_camera(y4m, {.loops = loops}, std::make_shared<CameraLog>());
    const firmware::Config cfg = sim_config(y4m, dir / "soak.btn", dir / "store", {{"log.level", "error"}});
    const double t0 = now_s();
    int rc = -1;
    {
        auto daemon = firmware::Daemon::create(cfg, run);
        CHECK_TRUE_TEXT(daemon.ok(), daemon.ok() ? "" : daemon.error().message.c_str());
        host.daemon = daemon.value().get();
        rc = daemon.value()->run();
    }
    const double elapsed = now_s() - t0;
    CHECK_EQUAL(0, rc);
    CHECK_TRUE_TEXT(host.problems.empty(), host.problems.c_str());
    CHECK_EQUAL(takes, host.stored);
    CHECK_EQUAL(takes, host.pulled);
    const StoreCheck end = check_store(dir / "store");
    CHECK_TRUE_TEXT(end.ok() && end.ids.size() <= 9, end.problems.c_str());
    CHECK_EQUAL(static_cast<store::TakeId>(takes), end.ids.back());  // every id used once, in order

    std::string table = "\n  takes   VmRSS kB   VmHWM kB   fds   ms/take   CPU ms/take   on device   pulled";
    char line[128];
    for (const Sample& s : host.samples) {
        std::snprintf(line, sizeof line, "\n  %5d   %8ld   %8ld   %3d   %7.2f   %11.2f   %9zu   %6zu", s.takes,
                      s.rss_kb, s.hwm_kb, s.fds, s.take_ms, s.take_cpu_ms, s.in_store, s.in_library);
        table += line;
    }
    // Flat: after the first 100 takes (warm-up), memory grows by at most 2 MB, no descriptor is
    // left open, and a take costs no more CPU at the end than after the warm-up: the median CPU
    // time of the last 100 takes over that of takes 101-200, in this run, below kMaxCpuGrowth.
    // Medians of CPU time (not wall time, which other programs inflate: printed, not judged) keep
    // a busy machine's noise out; a cost that grows with the stores (the walk space() once did:
    // 1.38 over 1000 takes) does not pass.
    constexpr double kMaxCpuGrowth = 1.3;
    CHECK_TRUE(host.samples.size() >= 2);
    const Sample& first = host.samples.front();
    const Sample& last = host.samples.back();
    CHECK_TRUE_TEXT(last.rss_kb - first.rss_kb <= 2048, table.c_str());
    CHECK_TRUE_TEXT(last.hwm_kb - first.hwm_kb <= 2048, table.c_str());
    for (const Sample& s : host.samples) CHECK_EQUAL_TEXT(first.fds, s.fds, table.c_str());
    const double cpu_growth = last.take_cpu_ms / std::max(host.samples[1].take_cpu_ms, 1e-3);
    std::snprintf(line, sizeof line, "\n  CPU per take, last 100 over takes 101-200: %.3f (at most %.2f)", cpu_growth,
                  kMaxCpuGrowth);
    table += line;
    CHECK_TRUE_TEXT(cpu_growth < kMaxCpuGrowth, table.c_str());
    CHECK_EQUAL_TEXT(static_cast<std::size_t>(takes), last.in_library, table.c_str());
    std::snprintf(line, sizeof line,
                  "%d takes in %.1f s (%.1f ms a take); over the link: %d pulled (%.1f MB), %d deleted, %llu requests",
                  takes, elapsed, elapsed * 1000 / takes, host.pulled, host.link_bytes / 1e6, host.deleted,
                  static_cast<unsigned long long>(host.link_requests));
    UT_PRINT((std::string("soak: ") + line + "; memory, descriptors and time per take flat:" + table).c_str());
}
