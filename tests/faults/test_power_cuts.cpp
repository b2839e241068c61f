// Power cuts: easecamd dies (SIGKILL) at every durable-write step of a session that records,
// analyses, stores and updates takes, and at random moments of the real binary's life (starting,
// recording, analysing, storing, serving the link). After every cut the device's next start
// must find each take complete and verified, or absent; nothing stored earlier harmed; no take
// id handed out twice; and the device must start cleanly and record again.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numeric>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "faults/fault_support.h"
#include "support/scratch_dir.h"
#include "support/subprocess.h"

#include <CppUTest/TestHarness.h>
// after TestHarness.h, which it needs
#include <CppUTest/MemoryLeakWarningPlugin.h>

using namespace easecam;
using namespace easecam::faults;
namespace fs = std::filesystem;

namespace {

// One durable-write step of the reference session.
struct Step {
    io_fault::Op op;
    std::string path;
    uint64_t next_id = 0;  // for a rename into next-id: the value written (ids below it are spent)
};

// A session: take, take, long press (rejects the second), take.
constexpr const char* kSessionScript =
    "f0 press\nf1 release\nf20 press\nf21 release\n"
    "f24 press\nf25 release\nf44 press\nf45 release\n"
    "f50 press\nf98 release\n"
    "f100 press\nf101 release\nf120 press\nf121 release\n";
constexpr const char* kRestartScript = "f0 press\nf1 release\nf20 press\nf21 release\n";

int env_int(const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::atoi(v) : fallback;
}

std::string phase_of(const Step& s, const std::string& root) {
    const std::string& p = s.path;
    if (s.op == io_fault::Op::kMkdir && !contains(p, ".partial")) return "starting up";
    if (s.op == io_fault::Op::kSyncDir && p == root) return "starting a take";  // next-id's rename made durable
    if (contains(p, "/next-id") || (s.op == io_fault::Op::kMkdir && ends_with(p, ".partial"))) return "starting a take";
    if (contains(p, ".partial/frames.y4m") && s.op == io_fault::Op::kWrite) return "recording";
    if (contains(p, ".partial/frames.y4m")) return "analysing";  // the flush and fsync before the analysis
    if (contains(p, ".partial") || (s.op == io_fault::Op::kRename && contains(p, "/takes/take-")) ||
        (s.op == io_fault::Op::kSyncDir && (ends_with(p, "/takes") || ends_with(p, "/tmp"))))
        return "storing";
    if (contains(p, "/takes/take-")) return "updating (reject)";
    return "other";
}

std::vector<std::pair<std::string, std::string>> without_volatile(std::vector<std::pair<std::string, std::string>> files) {
    // analysis.json carries the wall-clock time of the take and how long things took: compare
    // the analysis itself (speed, timing, ...) and the metadata that must not change.
    for (auto& [name, bytes] : files) {
        if (name != "analysis.json") continue;
        auto doc = nlohmann::json::parse(bytes);
        doc["take"].erase("time");
        doc["take"].erase("durations");
        doc["take"].erase("rejected");  // checked on its own
        bytes = doc.dump();
    }
    files.erase(std::remove_if(files.begin(), files.end(), [](const auto& f) { return f.first == "MANIFEST"; }),
                files.end());
    return files;
}

}  // namespace

TEST_GROUP(PowerCuts) {
    std::unique_ptr<test::ScratchDir> dir;
    void setup() override { dir = std::make_unique<test::ScratchDir>("easecam-powercut"); }
    void teardown() override { dir.reset(); }
};

TEST(PowerCuts, KilledAtEveryDurableWriteStep) {
    const std::string y4m = *dir / "g.y4m";
    CHECK_EQUAL(128, write_gestures(y4m, 64, 48, 4));
    test::spit(*dir / "session.btn", kSessionScript);
    test::spit(*dir / "restart.btn", kRestartScript);
    const std::string baseline = *dir / "baseline";
    const std::string root = *dir / "store";

    // The store as the device left it yesterday: two takes.
    auto before = run_daemon(sim_config(y4m, *dir / "restart.btn", baseline));
    CHECK_EQUAL_TEXT(0, before.exit_code, before.log.c_str());
    auto base = check_store(baseline);
    CHECK_TRUE_TEXT(base.ok() && base.ids.size() == 1, base.problems.c_str());
    {
        auto again = run_daemon(sim_config(y4m, *dir / "restart.btn", baseline));
        CHECK_EQUAL(0, again.exit_code);
    }
    const std::vector<store::TakeId> earlier_ids{1, 2};
    std::map<store::TakeId, std::vector<std::pair<std::string, std::string>>> earlier;
    for (store::TakeId id : earlier_ids) earlier[id] = take_files(baseline + "/takes/" + store::take_dir_name(id));
    const auto reset_store = [&] {
        fs::remove_all(root);
        fs::copy(baseline, root, fs::copy_options::recursive);
    };

    // The reference session, every durable-write step traced.
    reset_store();
    std::vector<Step> steps;
    DaemonRun reference;
    {
        ScopedInjector trace([&](io_fault::Op op, const char* path) {
            Step s{op, path, 0};
            if (op == io_fault::Op::kRename && ends_with(path, "/next-id"))
                s.next_id = std::stoull(test::slurp(std::string(path) + ".tmp"));
            steps.push_back(std::move(s));
            return 0;
        });
        reference = run_daemon(sim_config(y4m, *dir / "session.btn", root));
    }
    CHECK_EQUAL_TEXT(0, reference.exit_code, reference.log.c_str());
    auto ref = check_store(root);
    CHECK_TRUE_TEXT(ref.ok(), ref.problems.c_str());
    CHECK_TRUE(ref.ids == (std::vector<store::TakeId>{1, 2, 3, 4, 5}));
    std::map<store::TakeId, std::vector<std::pair<std::string, std::string>>> made;
    for (store::TakeId id : {3u, 4u, 5u})
        made[id] = without_volatile(take_files(root + "/takes/" + store::take_dir_name(id)));
    // Where each take became a take (its folder renamed into takes/), and where take 4's
    // rejection became true (its MANIFEST replaced).
    std::map<store::TakeId, std::size_t> committed_at;
    std::size_t rejected_at = steps.size();
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const Step& s = steps[i];
        for (store::TakeId id : {3u, 4u, 5u}) {
            const std::string take = "/takes/" + store::take_dir_name(id);
            if (s.op == io_fault::Op::kRename && ends_with(s.path, take)) committed_at[id] = i;
            if (s.op == io_fault::Op::kRename && ends_with(s.path, take + "/MANIFEST") && id == 4) rejected_at = i;
        }
    }
    CHECK_EQUAL(3u, committed_at.size());
    CHECK(rejected_at < steps.size());

    // Kill at every step (or every n-th when the session is long and EASECAM_POWERCUT_STRIDE says so).
    const std::size_t stride = static_cast<std::size_t>(std::max(1, env_int("EASECAM_POWERCUT_STRIDE", 1)));
    std::map<std::string, int> cuts_by_phase;
    int cuts = 0, restarts_ok = 0, takes_checked = 0;
    std::string failures;
    for (std::size_t k = 0; k < steps.size(); k += stride) {
        reset_store();
        const pid_t child = fork();
        if (child == 0) {
            std::size_t n = 0;
            ScopedInjector cut([&](io_fault::Op, const char*) {
                if (n++ == k) raise(SIGKILL);  // the power goes before this step happens
                return 0;
            });
            const DaemonRun r = run_daemon(sim_config(y4m, *dir / "session.btn", root));
            _exit(r.exit_code == 0 ? 0 : 3);
        }
        int status = 0;
        waitpid(child, &status, 0);
        const std::string where = "cut before step " + std::to_string(k) + " (" + io_fault::op_name(steps[k].op) +
                                  " " + steps[k].path.substr(root.size()) + "): ";
        if (!WIFSIGNALED(status) || WTERMSIG(status) != SIGKILL) {
            failures += where + "the session did not die there (it is not deterministic)\n";
            continue;
        }
        ++cuts;
        ++cuts_by_phase[phase_of(steps[k], root)];

        // The next start: repair, then every take verifies.
        const StoreCheck after = check_store(root);
        if (!after.ok()) failures += where + after.problems;
        const std::set<store::TakeId> present(after.ids.begin(), after.ids.end());
        for (store::TakeId id : earlier_ids) {
            if (!present.count(id) || take_files(root + "/takes/" + store::take_dir_name(id)) != earlier[id])
                failures += where + "take " + std::to_string(id) + ", stored earlier, was harmed\n";
        }
        for (store::TakeId id : {3u, 4u, 5u}) {
            const bool should = committed_at[id] < k;
            if (present.count(id) != static_cast<std::size_t>(should)) {
                failures += where + "take " + std::to_string(id) + (should ? " is lost" : " appeared before its commit") + "\n";
                continue;
            }
            if (!should) continue;
            ++takes_checked;
            const std::string take_dir = root + "/takes/" + store::take_dir_name(id);
            auto files = take_files(take_dir);
            auto doc = nlohmann::json::parse(std::find_if(files.begin(), files.end(), [](auto& f) {
                                                 return f.first == "analysis.json";
                                             })->second);
            const bool rejected = doc["take"]["rejected"].get<bool>();
            if (id == 4 && rejected != (rejected_at < k))
                failures += where + "take 4's rejected flag is " + (rejected ? "true" : "false") + "\n";
            if (without_volatile(files) != made[id])
                failures += where + "take " + std::to_string(id) + " differs from the uninterrupted session's\n";
        }
        // Ids spent before the cut are never handed out again.
        uint64_t spent_below = 3;
        for (std::size_t i = 0; i < k; ++i) spent_below = std::max(spent_below, steps[i].next_id);
        const store::TakeId highest = after.ids.empty() ? 0 : after.ids.back();

        // The device starts cleanly and records a take, with a fresh id.
        const pid_t again = fork();
        if (again == 0) {
            const DaemonRun r = run_daemon(sim_config(y4m, *dir / "restart.btn", root));
            _exit(r.exit_code == 0 ? 0 : 3);
        }
        waitpid(again, &status, 0);
        const StoreCheck restarted = check_store(root);
        const store::TakeId fresh = restarted.ids.empty() ? 0 : restarted.ids.back();
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !restarted.ok() ||
            restarted.ids.size() != after.ids.size() + 1 || fresh < spent_below || fresh <= highest)
            failures += where + "the restart did not record a new take with a fresh id (got " + std::to_string(fresh) +
                        ", ids below " + std::to_string(spent_below) + " were spent)\n" + restarted.problems;
        else
            ++restarts_ok;
    }
    CHECK_TRUE_TEXT(failures.empty(), failures.c_str());
    CHECK(cuts >= 100);
    std::string phases;
    for (const auto& [phase, n] : cuts_by_phase) phases += (phases.empty() ? "" : ", ") + phase + " " + std::to_string(n);
    UT_PRINT(("power cuts at every durable-write step: " + std::to_string(steps.size()) + " steps, " +
              std::to_string(cuts) + " cuts (" + phases + "); after each: store repaired and verified, the 2 takes "
              "stored earlier byte-identical, " + std::to_string(takes_checked) + " committed takes identical to "
              "the uninterrupted session's, no id reused, " + std::to_string(restarts_ok) +
              " clean restarts that recorded a new take; nothing lost")
                 .c_str());
}

// The real easecamd binary killed at random moments of its life: starting, recording,
// analysing, storing, and serving its link afterwards (--stay; a host writes to the link). The
// store is checked after every kill; the next round is the device starting again on it.
// 1000 rounds (EASECAM_POWERCUT_ROUNDS), shared by lanes that run side by side
// (EASECAM_POWERCUT_LANES, default the cores, 2 to 8), each with its own stores and link: a
// round mostly waits for its kill, so lanes cut the wall time without changing what is cut.
// Lanes are threads: CppUTest's leak detector (its operator new) is not thread-safe, so this
// group runs without it.
TEST_GROUP(PowerCutsAtRandom) {
    std::unique_ptr<test::ScratchDir> dir;
    void setup() override {
        MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();
        dir = std::make_unique<test::ScratchDir>("easecam-powercut");
    }
    void teardown() override {
        dir.reset();
        MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
    }
};

TEST(PowerCutsAtRandom, RandomKillsOfTheRealDaemon) {
    const std::string y4m = *dir / "g.y4m";
    CHECK_EQUAL(128, write_gestures(y4m, 64, 48, 4));
    test::spit(*dir / "session.btn", kSessionScript);
    const auto argv = [&](const std::string& store_dir, const std::string& link, bool stay) {
        std::vector<std::string> a{EASECAMD, "--sim", "--frames", y4m, "--button", *dir / "session.btn",
                                   "--store", store_dir, "--link", link, "--set", "store.min_free_mb=0",
                                   "--set", "take.min_frames=8", "--log-level", "info"};
        if (stay) a.emplace_back("--stay");
        return a;
    };
    const int rounds = env_int("EASECAM_POWERCUT_ROUNDS", 1000);
    const int lanes = std::clamp(env_int("EASECAM_POWERCUT_LANES", static_cast<int>(std::thread::hardware_concurrency())), 2, 8);
    const auto mono_us = [] {
        timespec t{};
        clock_gettime(CLOCK_MONOTONIC, &t);
        return t.tv_sec * 1000000L + t.tv_nsec / 1000;
    };
    // Undisturbed runs, one a lane at once (the load the rounds will see), to spread the kills
    // over all of a run (and 30 % more of serving).
    std::vector<long> run_us(static_cast<std::size_t>(lanes));
    std::vector<int> warm_exit(static_cast<std::size_t>(lanes), -1);
    {
        std::vector<std::thread> warm;
        for (int l = 0; l < lanes; ++l)
            warm.emplace_back([&, l] {
                const long t0 = mono_us();
                const std::string lane = *dir / ("lane-" + std::to_string(l));
                fs::create_directories(lane);
                warm_exit[static_cast<std::size_t>(l)] = test::run_process(argv(lane + "/warmup", lane + "/link", false)).exit_code;
                run_us[static_cast<std::size_t>(l)] = mono_us() - t0;
            });
        for (auto& t : warm) t.join();
    }
    for (int e : warm_exit) CHECK_EQUAL(0, e);
    const long mean_run_us = std::accumulate(run_us.begin(), run_us.end(), 0L) / lanes;

    struct Lane {
        std::map<std::string, int> by_phase;
        std::string failures;
        int takes_verified = 0;
        std::string store_dir;
    };
    std::vector<Lane> results(static_cast<std::size_t>(lanes));
    std::atomic<int> next_round{0};
    std::atomic<bool> failed{false};
    const auto run_lane = [&](int l) {
        Lane& out = results[static_cast<std::size_t>(l)];
        const std::string lane = *dir / ("lane-" + std::to_string(l));
        const std::string link = lane + "/link";
        std::mt19937 rng(static_cast<unsigned>(7 + l));
        int store_no = 0, mine = 0;
        std::vector<store::TakeId> known;  // takes in the store after the lane's last round
        for (;;) {
            const int round = failed ? rounds : next_round++;
            if (round >= rounds) break;
            if (mine++ % 25 == 0) {  // a fresh store now and then keeps each check small
                out.store_dir = lane + "/store-" + std::to_string(store_no++);
                known.clear();
            }
            const std::string log = lane + "/round.log";
            fs::remove(log);
            const pid_t pid = test::spawn_process(argv(out.store_dir, link, true), log);
            const long at_us = static_cast<long>(rng() % static_cast<unsigned>(mean_run_us * 13 / 10 + 1));
            long slept = 0;
            // While it serves, a host writes to the link (bytes the device must read and survive).
            while (slept < at_us) {
                const long step = std::min(at_us - slept, 20000L);
                usleep(static_cast<useconds_t>(step));
                slept += step;
                if (slept > mean_run_us) {
                    const int fd = ::open(link.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
                    if (fd >= 0) {
                        const char junk[] = "\x7e\x00garbage\xff\x7e";
                        (void)!::write(fd, junk, sizeof junk);
                        ::close(fd);
                    }
                }
            }
            // Where it was: what the device last said, and what the store held at that moment.
            std::string phase = "starting";
            kill(pid, SIGKILL);
            int status = 0;
            waitpid(pid, &status, 0);
            const std::string said = test::slurp(log);
            const std::size_t st = said.rfind("state: ");
            if (st != std::string::npos) {
                const std::string state = said.substr(st + 7, said.find(' ', st + 7) - st - 7);
                phase = state == "idle" && contains(said, "camera: end of recording") ? "serving" : state;
            }
            std::error_code ec;
            for (fs::directory_iterator it(out.store_dir + "/tmp", ec), end; !ec && it != end; it.increment(ec))
                if (fs::exists(it->path() / "analysis.json", ec)) phase = "storing";
            if (!WIFSIGNALED(status)) phase = "exited";
            ++out.by_phase[phase];

            const StoreCheck after = check_store(out.store_dir);
            const std::string where = "round " + std::to_string(round) + " (lane " + std::to_string(l) + ", " + phase + "): ";
            if (!after.ok()) out.failures += where + after.problems;
            for (store::TakeId id : known) {
                // An earlier take is still there; its MANIFEST changes only when the long press marks
                // it rejected (checked as a whole by check_store).
                if (!std::binary_search(after.ids.begin(), after.ids.end(), id))
                    out.failures += where + "take " + std::to_string(id) + ", stored earlier, was lost\n";
            }
            known = after.ids;
            out.takes_verified += static_cast<int>(after.ids.size());
            if (!out.failures.empty()) failed = true;
        }
    };
    const long t0 = mono_us();
    {
        std::vector<std::thread> threads;
        for (int l = 0; l < lanes; ++l) threads.emplace_back(run_lane, l);
        for (auto& t : threads) t.join();
    }
    const long wall_ms = (mono_us() - t0) / 1000;
    std::map<std::string, int> by_phase;
    std::string failures;
    int takes_verified = 0;
    for (const Lane& r : results) {
        for (const auto& [phase, n] : r.by_phase) by_phase[phase] += n;
        failures += r.failures;
        takes_verified += r.takes_verified;
    }
    // And afterwards the device starts cleanly on a lane's last store and records its session.
    const std::string store_dir = results[0].store_dir;
    const std::size_t before = check_store(store_dir).ids.size();
    auto last = test::run_process(argv(store_dir, *dir / "lane-0/link", false));
    CHECK_EQUAL_TEXT(0, last.exit_code, last.err.c_str());
    const StoreCheck end = check_store(store_dir);
    CHECK_TRUE_TEXT(end.ok() && end.ids.size() == before + 3, (end.problems + last.err).c_str());
    CHECK_TRUE_TEXT(failures.empty(), failures.c_str());
    std::string phases;
    int done = 0;
    for (const auto& [phase, n] : by_phase) {
        phases += (phases.empty() ? "" : ", ") + phase + " " + std::to_string(n);
        done += n;
    }
    CHECK_EQUAL(rounds, done);
    UT_PRINT(("SIGKILL of the real easecamd at random moments: " + std::to_string(done) + " rounds in " +
              std::to_string(lanes) + " lanes, " + std::to_string(wall_ms / 1000) + " s (" + phases + "), run " +
              std::to_string(mean_run_us / 1000) + " ms; after each the store repaired and every take verified (" +
              std::to_string(takes_verified) + " take checks), no earlier take lost, and the device started cleanly "
              "after the last; nothing lost")
                 .c_str());
}

// SIGKILL keeps what the kernel already has; a real power cut also loses what was not yet on
// the disk. So the order of the session's durable-write steps is checked too: every file is
// fsynced after its last write and before the rename that commits it, a take's folder is
// fsynced after its files were created and before it is renamed into takes/, and every rename
// is followed by an fsync of its folder before anything else is committed.
TEST(PowerCuts, EveryCommitIsPrecededByTheFsyncsItNeeds) {
    const std::string y4m = *dir / "g.y4m";
    CHECK_EQUAL(128, write_gestures(y4m, 64, 48, 4));
    test::spit(*dir / "session.btn", kSessionScript);
    const std::string root = *dir / "store";
    std::vector<Step> steps;
    {
        ScopedInjector trace([&](io_fault::Op op, const char* path) {
            steps.push_back({op, path, 0});
            return 0;
        });
        const DaemonRun r = run_daemon(sim_config(y4m, *dir / "session.btn", root));
        CHECK_EQUAL_TEXT(0, r.exit_code, r.log.c_str());
    }
    using Op = io_fault::Op;
    const auto parent = [](const std::string& p) { return p.substr(0, p.find_last_of('/')); };
    std::map<std::string, std::size_t> last_write, last_sync, last_create_in, last_dir_sync;
    std::string failures;
    int renames = 0, files_checked = 0;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const Step& s = steps[i];
        switch (s.op) {
            case Op::kCreate: last_create_in[parent(s.path)] = i; [[fallthrough]];
            case Op::kWrite: last_write[s.path] = i; break;
            case Op::kSync: last_sync[s.path] = i; break;
            case Op::kSyncDir: last_dir_sync[s.path] = i; break;
            case Op::kMkdir: last_create_in[parent(s.path)] = i; break;
            case Op::kRename: {
                ++renames;
                // What is being committed: a folder (a take) or one file (next-id, MANIFEST, NAME.new).
                const bool take = ends_with(parent(s.path), "/takes") && !contains(s.path, "/MANIFEST");
                std::vector<std::string> sources;
                std::string from_dir;
                if (take) {
                    from_dir = root + "/tmp/" + s.path.substr(s.path.find_last_of('/') + 1) + ".partial";
                    for (const auto& [path, at] : last_write)
                        if (path.rfind(from_dir + "/", 0) == 0) sources.push_back(path);
                } else {
                    from_dir = parent(s.path);
                    for (const std::string& src : {s.path + ".tmp", s.path + ".new"})
                        if (last_write.count(src)) sources.push_back(src);
                }
                for (const std::string& src : sources) {
                    ++files_checked;
                    if (!last_sync.count(src) || last_sync[src] < last_write[src])
                        failures += "rename to " + s.path + ": " + src + " not fsynced after its last write\n";
                }
                // A folder renamed into place carries its entries: they must be on the disk first.
                // (A file renamed over another needs only its data; the folder fsync below
                // makes the new name durable.)
                if (take && last_create_in.count(from_dir) &&
                    (!last_dir_sync.count(from_dir) || last_dir_sync[from_dir] < last_create_in[from_dir]))
                    failures += "rename to " + s.path + ": " + from_dir + " not fsynced after files were created in it\n";
                // The rename itself is durable once its folder is fsynced, before anything else is committed.
                bool synced = false;
                for (std::size_t j = i + 1; j < steps.size() && !synced; ++j) {
                    if (steps[j].op == Op::kSyncDir && steps[j].path == parent(s.path)) synced = true;
                    else if (steps[j].op == Op::kRename) break;
                }
                if (!synced) failures += "rename to " + s.path + ": its folder is not fsynced before the next commit\n";
                break;
            }
            case Op::kRemove: break;
        }
    }
    CHECK_TRUE_TEXT(failures.empty(), failures.c_str());
    CHECK(renames >= 10);
    UT_PRINT(("durability order: " + std::to_string(steps.size()) + " steps, " + std::to_string(renames) +
              " commits (renames), " + std::to_string(files_checked) +
              " files each fsynced after its last write and before its commit, each take folder fsynced "
              "before its rename, each rename's folder fsynced after it")
                 .c_str());
}
