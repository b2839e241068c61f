// What the hostile tests share: the host tool's command line (also under a memory cap), waiting
// for a path to appear, small inputs, and an appliance (the real easecamd, simulated camera and
// button) serving a take it recorded.
#pragma once

#include <sys/stat.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "protocol/process.h"
#include "support/scratch_dir.h"

namespace easecam::test {

inline std::vector<std::string> host_tool(std::vector<std::string> args) {
    args.insert(args.begin(), EASECAM_HOST_TOOL);
    return args;
}

// True once `path` exists (a link's symlink, say), false after `timeout_ms`.
inline bool wait_for(const std::string& path, int timeout_ms) {
    for (int waited = 0; waited < timeout_ms; waited += 20) {
        struct stat st {};
        if (::lstat(path.c_str(), &st) == 0) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

}  // namespace easecam::test

namespace easecam::test::hostile {

// The host tool with these arguments under a 4 GB address-space limit, so that a size the old
// code tried to allocate fails at once instead of filling the machine (not under the
// sanitizers, whose shadow memory needs far more address space).
RunResult run_limited(const std::vector<std::string>& args, const std::string& scratch, int timeout_ms = 30000);

// A three-frame curve JSON (24 fps) in `dir`: the smallest TAKE the curve commands read.
std::string write_small_curve(const ScratchDir& dir);

// A gesture video made by easecam_synth (--frames REST,MOVE,REST, --size WxH) at `path`.
void make_gesture_video(const std::string& path, const std::string& frames = "15,40,15",
                        const std::string& size = "160x120");

// An appliance with one take of about `take_frames` frames of `video` in its store (one easecamd
// run, its button script pressing at frame 2 and again `take_frames` later), then a second
// easecamd on that store answering on `link` until the object goes away.
class Appliance {
public:
    Appliance(const ScratchDir& dir, const std::string& name, const std::string& video, int take_frames = 25);
    bool ok() const { return ok_; }
    const std::string& link() const { return link_; }
    const std::string& store() const { return store_; }
    std::string why() const { return why_; }

private:
    std::string link_, store_, why_;
    std::unique_ptr<Child> daemon_;
    bool ok_ = false;
};

}  // namespace easecam::test::hostile

namespace easecam::test::hostile {

// run_command() that also gives the child's peak resident memory (kB, from wait4).
RunResult run_measured(const std::vector<std::string>& argv, const std::string& scratch, long& max_rss_kb);

}  // namespace easecam::test::hostile
