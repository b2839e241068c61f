#include "hostile/hostile_support.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <thread>

extern char** environ;

namespace easecam::test::hostile {

RunResult run_limited(const std::vector<std::string>& args, const std::string& scratch, int timeout_ms) {
#ifdef EASECAM_SANITIZED
    return run_command(host_tool(args), scratch, timeout_ms);
#else
    std::vector<std::string> argv{"/bin/sh", "-c", "ulimit -v 4000000 && exec \"$0\" \"$@\""};
    for (auto& a : host_tool(args)) argv.push_back(a);
    return run_command(argv, scratch, timeout_ms);
#endif
}

std::string write_small_curve(const ScratchDir& dir) {
    const std::string path = dir / "curve.json";
    spit(path, R"({"format": "easecam-curve", "fps": 24, "timing": [0.25, 0.5, 0.25]})");
    return path;
}

void make_gesture_video(const std::string& path, const std::string& frames, const std::string& size) {
    const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + path + " --frames " + frames + " --size " +
                              size + " >/dev/null 2>&1";
    if (std::system(synth.c_str()) != 0) std::remove(path.c_str());
}

Appliance::Appliance(const ScratchDir& dir, const std::string& name, const std::string& video, int take_frames) {
    store_ = dir / (name + "-store");
    link_ = dir / (name + ".pty");
    const std::string script = "f2 press\nf3 release\nf" + std::to_string(2 + take_frames) + " press\nf" +
                               std::to_string(3 + take_frames) + " release\n";
    const std::string button = dir / (name + ".btn");
    spit(button, script);
    auto first = run_command({EASECAM_DAEMON, "--sim", "--frames", video, "--button", button, "--link", link_,
                              "--store", store_},
                             dir.path());
    if (first.status != 0) {
        why_ = "easecamd (recording) exited " + std::to_string(first.status) + ": " + first.err;
        return;
    }
    daemon_ = std::make_unique<Child>(
        std::vector<std::string>{EASECAM_DAEMON, "--sim", "--frames", video, "--link", link_, "--store", store_, "--stay"},
        dir / (name + "-daemon.out"), dir / (name + "-daemon.err"));
    if (!daemon_->started() || !wait_for(link_, 10000)) {
        why_ = "easecamd made no link " + link_;
        return;
    }
    ok_ = true;
}

RunResult run_measured(const std::vector<std::string>& argv, const std::string& scratch, long& max_rss_kb) {
    RunResult r;
    max_rss_kb = -1;
    const std::string out = scratch + "/measured.out", err = scratch + "/measured.err";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return r;
    int status = 0;
    struct rusage ru {};
    if (::wait4(pid, &status, 0, &ru) != pid) return r;
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    max_rss_kb = ru.ru_maxrss;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

}  // namespace easecam::test::hostile
