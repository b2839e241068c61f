// Shared pieces of the fault and soak tests (tests/faults/, tests/soak/): tiny recorded
// gestures, the real daemon run in-process on a simulation configuration, injectors for the
// store's io_fault seam, a camera that misbehaves on cue, and a check of a whole take store.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "config.h"
#include "daemon.h"
#include "easecam/common/io_fault.h"
#include "easecam/common/take_store.h"
#include "easecam/hal/recorded_camera.h"

namespace easecam::faults {

// A mono 30 fps Y4M of `repeats` different synthetic gestures in a row (rest, move, rest each); returns
// the number of frames written.
int write_gestures(const std::string& path, int width, int height, int repeats = 1, int rest_before = 8,
                   int move = 16, int rest_after = 8);

// A fast simulation: recorded camera on `frames`, scripted button, simulated LED, no link,
// store at `store` (no free-space margin), takes of at least 8 frames, warnings only in the log.
// `extra` overrides any key.
firmware::Config sim_config(const std::string& frames, const std::string& script, const std::string& store,
                            const std::vector<std::pair<std::string, std::string>>& extra = {});

// easecamd in this process; every log line is kept.
struct DaemonRun {
    int exit_code = -1;        // run()'s, or -1 when the daemon could not start
    std::string start_error;   // why it could not start
    std::string log;           // one line per entry, "level: text"
    bool logged(const std::string& text) const { return log.find(text) != std::string::npos; }
};
DaemonRun run_daemon(const firmware::Config& config, firmware::RunOptions run = {});

// Installs an injector for the duration of a scope. The function sees each durable-write step
// (create, write, fsync, rename, ...) and returns 0 to let it happen or an errno to fail it.
class ScopedInjector {
public:
    using Fn = std::function<int(io_fault::Op, const char*)>;
    explicit ScopedInjector(Fn fn);
    ~ScopedInjector();
    ScopedInjector(const ScopedInjector&) = delete;
    ScopedInjector& operator=(const ScopedInjector&) = delete;

private:
    static int call(io_fault::Op op, const char* path, void* self);
    Fn fn_;
};

bool ends_with(const std::string& s, const std::string& suffix);
bool contains(const std::string& s, const std::string& part);

// Opens a store as the device does on start-up (a writer: repairs what was half done), then
// reads every take with every checksum. `problems` is empty when all is well.
struct StoreCheck {
    std::vector<store::TakeId> ids;
    std::vector<std::string> recovery_log;
    std::string problems;
    bool ok() const { return problems.empty(); }
};
StoreCheck check_store(const std::string& root);

// A take's files as bytes, by name (for "nothing stored earlier was touched").
std::vector<std::pair<std::string, std::string>> take_files(const std::string& take_dir);

// Acts at chosen camera frames (counted from 0 over the whole run): fills a disk, frees it,
// deletes a take ... through RunOptions::probe, from inside the daemon's loop.
class FrameActions final : public firmware::FrameProbe {
public:
    void at(int64_t frame, std::function<void()> action) { actions_.emplace_back(frame, std::move(action)); }
    // Called after every frame with (frame number, state after it).
    std::function<void(int64_t, firmware::State)> every;
    void before_frame() override {}
    void after_frame(firmware::State before, firmware::State after, int32_t take_frames) override;
    int64_t frames() const { return frame_; }

private:
    std::vector<std::pair<int64_t, std::function<void()>>> actions_;
    int64_t frame_ = 0;
};

// A recorded camera with trouble on cue. Frame numbers count the frames delivered since the
// camera was (re)started; `opens` counts open() calls, and `fail_opens` of them (after the
// first) fail as a camera that is not (yet) back would.
struct CameraTrouble {
    int32_t wrong_size_at = -1;   // this frame comes 2 px narrower than the stream
    int32_t vanish_at = -1;       // next_frame() fails here ("device vanished"), as V4L2's ENODEV
    int fail_opens = 0;           // re-opens that fail before the camera is back
    int loops = 1;                // plays the file this many times (sequence and time continue)
};
struct CameraLog {
    int opens = 0;
    int failed_opens = 0;
    int64_t frames = 0;
};
std::function<std::unique_ptr<hal::Camera>(const hal::Clock&)> troubled_camera(
    const std::string& frames, CameraTrouble trouble, std::shared_ptr<CameraLog> log);

}  // namespace easecam::faults
