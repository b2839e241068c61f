#include "faults/fault_support.h"

#include <algorithm>
#include <cerrno>
#include <filesystem>

#include "easecam/common/log.h"
#include "easecam/common/y4m.h"
#include "support/scratch_dir.h"
#include "support/synth.h"

namespace easecam::faults {

namespace fs = std::filesystem;

int write_gestures(const std::string& path, int width, int height, int repeats, int rest_before, int move,
                   int rest_after) {
    media::Y4mInfo info;
    info.width = width;
    info.height = height;
    info.fps_num = 30;
    info.chroma = media::Chroma::kMono;
    auto w = media::Y4mWriter::create(path, info);
    if (!w) return 0;
    int n = 0;
    for (int r = 0; r < repeats; ++r) {
        // Each gesture travels a little further, so that no two takes hold the same frames.
        synth::GestureSpec spec;
        spec.width = width;
        spec.height = height;
        spec.dx = width * (0.3 + 0.05 * (r % 4));
        spec.hand_scale = width / 160.0;
        spec.rest_before = rest_before;
        spec.move_frames = move;
        spec.rest_after = rest_after;
        spec.seed = static_cast<uint32_t>(r + 1);
        for (const auto& f : synth::render_gesture(spec).frames)
            if (w->write_frame(f)) ++n;
    }
    return w->close() ? n : 0;
}

firmware::Config sim_config(const std::string& frames, const std::string& script, const std::string& store,
                            const std::vector<std::pair<std::string, std::string>>& extra) {
    firmware::Config c;
    std::vector<std::pair<std::string, std::string>> keys{{"camera.backend", "recorded"},
                                                          {"camera.frames", frames},
                                                          {"button.backend", script.empty() ? "none" : "script"},
                                                          {"led.backend", "sim"},
                                                          {"link.backend", "none"},
                                                          {"store.path", store},
                                                          {"store.min_free_mb", "0"},
                                                          {"take.min_frames", "8"},
                                                          {"take.max_seconds", "10"},
                                                          {"log.level", "warning"}};
    if (!script.empty()) keys.emplace_back("button.script", script);
    keys.insert(keys.end(), extra.begin(), extra.end());
    for (const auto& [k, v] : keys)
        if (Status s = firmware::apply_setting(c, k, v); !s) throw std::runtime_error(s.error().message);
    return c;
}

namespace {

void keep_line(log::Level level, const char* line, void* context) {
    auto* out = static_cast<std::string*>(context);
    static const char* const kNames[] = {"error", "warning", "info", "debug"};
    *out += kNames[static_cast<int>(level)];
    *out += ": ";
    *out += line;
    *out += '\n';
}

}  // namespace

DaemonRun run_daemon(const firmware::Config& config, firmware::RunOptions run) {
    DaemonRun result;
    run.sim = true;
    log::set_sink(keep_line, &result.log);
    {
        auto daemon = firmware::Daemon::create(config, run);
        if (daemon) result.exit_code = daemon.value()->run();
        else result.start_error = daemon.error().message;
    }
    log::set_sink(nullptr, nullptr);
    log::set_level(log::Level::kInfo);
    return result;
}

ScopedInjector::ScopedInjector(Fn fn) : fn_(std::move(fn)) { io_fault::install(&ScopedInjector::call, this); }
ScopedInjector::~ScopedInjector() { io_fault::install(nullptr, nullptr); }
int ScopedInjector::call(io_fault::Op op, const char* path, void* self) {
    return static_cast<ScopedInjector*>(self)->fn_(op, path);
}

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

StoreCheck check_store(const std::string& root) {
    StoreCheck check;
    auto store = store::TakeStore::open(root);
    if (!store) {
        check.problems = "store does not open: " + store.error().message;
        return check;
    }
    check.recovery_log = store->recovery_log();
    auto ids = store->list();
    if (!ids) {
        check.problems = ids.error().message;
        return check;
    }
    check.ids = ids.value();
    for (store::TakeId id : check.ids)
        if (auto take = store->read(id, store::Verify::kAll); !take) check.problems += take.error().message + "\n";
    std::error_code ec;
    if (!fs::is_empty(root + "/tmp", ec)) check.problems += "tmp/ is not empty after the repair\n";
    if (!fs::is_empty(root + "/trash", ec)) check.problems += "trash/ is not empty after the repair\n";
    return check;
}

std::vector<std::pair<std::string, std::string>> take_files(const std::string& take_dir) {
    std::vector<std::pair<std::string, std::string>> files;
    std::error_code ec;
    for (fs::directory_iterator it(take_dir, ec), end; !ec && it != end; it.increment(ec))
        files.emplace_back(it->path().filename().string(), test::slurp(it->path().string()));
    std::sort(files.begin(), files.end());
    return files;
}

void FrameActions::after_frame(firmware::State, firmware::State after, int32_t) {
    for (auto& [frame, action] : actions_)
        if (frame == frame_) action();
    if (every) every(frame_, after);
    ++frame_;
}

namespace {

class TroubledCamera final : public hal::Camera {
public:
    TroubledCamera(const std::string& frames, CameraTrouble trouble, std::shared_ptr<CameraLog> log,
                   const hal::Clock& clock)
        : inner_({frames, false, {}, {}}, clock), trouble_(trouble), log_(std::move(log)) {}

    std::string describe() const override { return "troubled:" + inner_.describe(); }
    Expected<hal::StreamFormat> open(const hal::CameraRequest& request) override {
        ++log_->opens;
        if (log_->opens > 1 && log_->failed_opens < trouble_.fail_opens) {
            ++log_->failed_opens;
            errno = ENODEV;
            return errno_error("cannot open", "/dev/video-troubled");
        }
        return inner_.open(request);
    }
    Status start() override {
        loops_left_ = trouble_.loops - 1;
        time_offset_ = 0;
        return inner_.start();
    }
    void stop() override { inner_.stop(); }
    int wait_fd() const override { return inner_.wait_fd(); }
    int64_t next_due_ns() const override {
        const int64_t due = inner_.next_due_ns();
        return due == hal::kNever ? due : due + time_offset_;
    }
    Expected<hal::FrameResult> next_frame(hal::CameraFrame& out) override {
        if (log_->frames == trouble_.vanish_at) {
            ++log_->frames;  // once
            return make_error(describe() + ": device vanished (ENODEV)");
        }
        auto r = inner_.next_frame(out);
        if (r && r.value() == hal::FrameResult::kEnded && loops_left_ > 0) {
            // Play the file again, as one long recording: sequence numbers and time go on.
            --loops_left_;
            sequence_base_ += static_cast<uint32_t>(inner_.frame_count());
            if (Status s = inner_.start(); !s) return s.error();
            r = inner_.next_frame(out);
            if (r && r.value() == hal::FrameResult::kFrame)  // one frame period after the last one
                time_offset_ = last_ns_ + inner_.frame_period_ns() - out.timestamp_ns;
        }
        if (!r || r.value() != hal::FrameResult::kFrame) return r;
        out.sequence += sequence_base_;
        out.timestamp_ns += time_offset_;
        last_ns_ = out.timestamp_ns;
        if (log_->frames == trouble_.wrong_size_at) out.luma.width -= 2;
        ++log_->frames;
        return r;
    }
    void release(const hal::CameraFrame& frame) override { inner_.release(frame); }
    std::string end_reason() const override { return inner_.end_reason(); }

private:
    hal::RecordedCamera inner_;
    CameraTrouble trouble_;
    std::shared_ptr<CameraLog> log_;
    int loops_left_ = 0;
    uint32_t sequence_base_ = 0;
    int64_t time_offset_ = 0;  // added to the inner camera's timestamps after a loop
    int64_t last_ns_ = 0;
};

}  // namespace

std::function<std::unique_ptr<hal::Camera>(const hal::Clock&)> troubled_camera(const std::string& frames,
                                                                                CameraTrouble trouble,
                                                                                std::shared_ptr<CameraLog> log) {
    return [=](const hal::Clock& clock) -> std::unique_ptr<hal::Camera> {
        return std::make_unique<TroubledCamera>(frames, trouble, log, clock);
    };
}

}  // namespace easecam::faults
