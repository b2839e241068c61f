#include "daemon.h"

#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "easecam/common/analysis_json.h"
#include "easecam/common/log.h"
#include "easecam/common/y4m.h"
#include "easecam/hal/gpio.h"
#include "service.h"

namespace easecam::firmware {

namespace {

constexpr int64_t kStatsMarginBytes = 1 << 20;  // analysis.json and MANIFEST of one take

MachineConfig machine_config(const Config& c) {
    MachineConfig m;
    m.long_press_ns = int64_t{c.take.long_press_ms} * hal::kNsPerMs;
    m.max_frames = take_max_frames(c);
    m.min_frames = c.take.min_frames;
    return m;
}

}  // namespace

Status Daemon::try_inputs_of(const Config& next) const {
    const Config::Button& b = next.button;
    const Config::Button& now = config_.button;
    // The line this appliance holds already works (and cannot be requested twice).
    const bool held = now.backend == ButtonBackend::kGpio && now.line.chip == b.line.chip && now.line.offset == b.line.offset;
    if (b.backend == ButtonBackend::kGpio && !held)
        if (auto t = make_gpio_button(b, run_.gpio); !t) return t.error();
    if (b.backend == ButtonBackend::kScript && !b.script.empty())
        if (auto t = hal::ScriptedButton::load(b.script); !t) return t.error();
    const bool playing = config_.camera.backend == CameraBackend::kRecorded && config_.camera.frames == next.camera.frames;
    if (next.camera.backend == CameraBackend::kRecorded && !playing) {
        hal::RecordedCamera camera(recorded_options(next.camera), *clock_);
        if (auto f = camera.open({}); !f) return f.error();
    }
    return {};
}

Daemon::Daemon(ConfigStack config, const RunOptions& run)
    : stack_(std::move(config)),
      config_(stack_.config()),
      run_(run),
      debouncer_(int64_t{config_.button.debounce_ms} * hal::kNsPerMs),
      machine_(machine_config(config_), *this) {}

Daemon::~Daemon() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        worker_quit_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
    if (camera_ && camera_running_) camera_->stop();
}

Expected<std::unique_ptr<Daemon>> Daemon::create(ConfigStack config, const RunOptions& run) {
    std::unique_ptr<Daemon> d(new Daemon(std::move(config), run));
    if (Status s = d->init(); !s) return s.error();
    return d;
}

Expected<std::unique_ptr<Daemon>> Daemon::create(const Config& config, const RunOptions& run) {
    return create(ConfigStack::fixed(config), run);
}

ConfigSetResult Daemon::set_config(std::string_view key, std::string_view value) {
    using Outcome = ConfigSetResult::Outcome;
    ConfigSetResult r;
    const auto refuse = [&](Outcome o, std::string message) {
        r.outcome = o;
        r.message = std::move(message);
        return r;
    };
    // Saving syncs the storage the frames go to: never in the middle of a take.
    const State state = machine_.state();
    if (state == State::kRecording || state == State::kAnalysing)
        return refuse(Outcome::kBusy, std::string("a take is being ") +
                                          (state == State::kRecording ? "recorded" : "analysed") +
                                          "; change the configuration once it is stored");
    ConfigChange change = stack_.change(key, value);
    switch (change.refusal) {
        case ConfigRefusal::kNone: break;
        case ConfigRefusal::kUnknownKey: return refuse(Outcome::kUnknownKey, change.message);
        case ConfigRefusal::kBadValue: return refuse(Outcome::kBadValue, change.message);
        case ConfigRefusal::kNotOverLink: return refuse(Outcome::kNotOverLink, change.message);
    }
    // A restart must be able to open what the change names (`button.backend = gpio` without a
    // GPIO chip made easecamd exit at every start, so the link never came back to undo it).
    if (change.apply == ConfigApply::kRestart)
        if (Status s = try_inputs_of(change.config); !s)
            return refuse(Outcome::kBadValue, change.key + " = " + change.value + " would stop easecamd from starting: " +
                                                  s.error().message);
    // What applies before a restart must also suit the camera format granted at start-up.
    Config running = config_;
    if (change.apply != ConfigApply::kRestart) {
        if (Status s = apply_setting(running, change.key, change.value); !s)
            return refuse(Outcome::kBadValue, s.error().message);
        const algo::AnalysisConfig a = analysis_for(running, format_.width, format_.height);
        if (algo::Status s = algo::validate(a.engine); format_.width > 0 && !s)
            return refuse(Outcome::kBadValue, change.key + " = " + change.value + " does not suit the camera's " +
                                                  std::to_string(format_.width) + "x" +
                                                  std::to_string(format_.height) + " frames: " + s.message());
    }
    if (Status s = write_file_atomic(stack_.settings_path(), change.settings_text); !s)
        return refuse(Outcome::kIoError, "cannot save the change: " + s.error().message);
    stack_.accept(change);
    r.value = change.value;
    r.apply = change.apply;
    if (change.apply == ConfigApply::kRestart) {
        EC_INFO("config: %s = %s saved in %s; takes effect when easecamd restarts", change.key.c_str(),
                change.value.c_str(), stack_.settings_path().c_str());
        return r;
    }
    config_ = running;
    log::set_level(config_.log_level);
    machine_.set_config(machine_config(config_));
    if (format_.width > 0) take_config_ = analysis_for(config_, format_.width, format_.height);
    EC_INFO("config: %s = %s (saved in %s)", change.key.c_str(), change.value.c_str(), stack_.settings_path().c_str());
    return r;
}

Status Daemon::init() {
    log::set_level(config_.log_level);
    // The fast simulation: a recording played as fast as consumed runs on a virtual clock.
    const bool fast = config_.camera.backend == CameraBackend::kRecorded && !config_.camera.realtime;
    if (fast) {
        auto vc = std::make_unique<hal::ManualClock>(wall_.now_ns());
        virtual_clock_ = vc.get();
        clock_ = std::move(vc);
    } else {
        clock_ = std::make_unique<hal::MonotonicClock>();
    }
    inline_analysis_ = fast;

    // Signals arrive as a descriptor in the loop; blocked before any thread starts.
    sigset_t mask;
    sigemptyset(&mask);
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
    sigaddset(&mask, SIGHUP);
    if (pthread_sigmask(SIG_BLOCK, &mask, nullptr) != 0) return make_error("cannot block signals");
    signal_fd_.reset(::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC));
    if (!signal_fd_) return errno_error("cannot create", "signalfd");
    ::signal(SIGPIPE, SIG_IGN);

    // After the signal mask: the engine's threads inherit it, so signals reach signal_fd_ only.
    band_workers_ = std::make_unique<BandWorkers>(BandWorkers::resolve(config_.analysis_threads));
    engine_ = std::make_unique<algo::SpeedEngine>();
    engine_->set_band_runner(band_workers_.get());
    analysis_ = std::make_unique<algo::TakeAnalysis>();
    EC_DEBUG("speed engine: %zu bytes on %d threads, take analysis: %zu bytes", algo::SpeedEngine::footprint_bytes(),
             band_workers_->concurrency(), sizeof(algo::TakeAnalysis));

    // LED first, so that every error after this can be shown.
    if (auto led = make_led(config_.led, run_.gpio); led) led_ = std::move(led.value());
    led_driver_ = LedDriver(led_.get());

    auto button = make_button(config_.button, run_.gpio);
    if (!button) return button.error();
    button_ = std::move(button.value());

    auto link = make_link(config_.link);
    if (!link) return link.error();
    link_ = std::move(link.value());
    pty_ = dynamic_cast<hal::PtyLink*>(link_.get());
    if (link_) {
        handler_ = make_link_handler(*this, *link_);
        if (pty_)
            EC_INFO("link: pseudo-terminal %s%s%s", pty_->peer_path().c_str(),
                    pty_->symlink_path().empty() ? "" : ", symlink ", pty_->symlink_path().c_str());
        else EC_INFO("link: %s", link_->describe().c_str());
    }

    auto camera = make_camera(config_.camera, *clock_, run_.camera_factory);
    if (!camera) return camera.error();
    camera_ = std::move(camera->camera);
    camera_ends_with_file_ = camera->ends_with_file;
    camera_plays_configured_file_ = camera->plays_configured_file;

    if (!inline_analysis_) {
        job_fd_.reset(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
        if (!job_fd_) return errno_error("cannot create", "eventfd");
        worker_ = std::thread([this] { worker_main(); });
    }
    watchdog_period_ns_ = config_.watchdog_ms > 0 ? int64_t{config_.watchdog_ms} * hal::kNsPerMs
                                                   : service::watchdog_period_ns();
    if (watchdog_period_ns_ > 0) watchdog_due_ns_ = wall_.now_ns();

    const int64_t now = clock_->now_ns();
    machine_.start(now);
    if (!run_.settings_fallback.empty()) {
        std::string keys;
        for (const Setting& k : stack_.saved_but_not_in_force()) keys += (keys.empty() ? "" : ", ") + k.key + " = " + k.value;
        EC_WARN("started with the last working settings: the saved ones (%s%s%s) failed: %s", stack_.settings_path().c_str(),
                keys.empty() ? "" : ": ", keys.c_str(), run_.settings_fallback.c_str());
        show(LedPattern::kSettingsFallback, now);
    }
    if (Status s = open_store(); !s) machine_.fail(ErrorKind::kStorage, s.error().message, now);
    if (Status s = open_camera(); !s) {
        if (camera_plays_configured_file_) return s;  // a file that cannot be played will not heal
        machine_.fail(ErrorKind::kCamera, s.error().message, now);
    }
    if (Status s = stack_.save_last_working(); !s)
        EC_WARN("cannot keep the settings as the last working ones: %s", s.error().message.c_str());
    return {};
}

Status Daemon::open_store() {
    store::StoreOptions o;
    o.budget_bytes = config_.store.budget_mb << 20;
    o.min_free_bytes = config_.store.min_free_mb << 20;
    auto s = store::TakeStore::open(config_.store.path, o);
    if (!s) {
        store_error_ = s.error().message;
        return s.error();
    }
    store_.emplace(std::move(s.value()));
    store_error_.clear();
    for (const std::string& line : store_->recovery_log()) EC_WARN("store: %s", line.c_str());
    auto ids = store_->list();
    if (ids && !ids->empty()) status_.last_take = ids->back();
    EC_INFO("store: %s (%zu takes, next id %u)", store_->root().c_str(), ids ? ids->size() : 0, store_->next_id());
    return {};
}

Status Daemon::open_camera() {
    hal::CameraRequest req{config_.camera.width, config_.camera.height, config_.camera.fps_num, config_.camera.fps_den};
    auto f = camera_->open(req);
    if (!f) return f.error();
    format_ = f.value();
    take_config_ = analysis_for(config_, format_.width, format_.height);
    if (algo::Status s = algo::validate(take_config_.engine); !s)
        return make_error(camera_->describe() + ": frames of " + std::to_string(format_.width) + "x" +
                          std::to_string(format_.height) + " do not suit the analysis: " + s.message());
    if (Status s = camera_->start(); !s) return s;
    camera_running_ = true;
    camera_finished_ = false;
    packed_luma_.assign(static_cast<std::size_t>(format_.width) * format_.height, 0);
    status_.width = format_.width;
    status_.height = format_.height;
    status_.fps_num = format_.fps_num;
    status_.fps_den = format_.fps_den;
    EC_INFO("camera: %s, %dx%d %s at %d/%d fps", camera_->describe().c_str(), format_.width, format_.height,
            format_.pixel_format.c_str(), format_.fps_num, format_.fps_den);
    if (format_.width != config_.camera.width || format_.height != config_.camera.height ||
        int64_t{format_.fps_num} * config_.camera.fps_den != int64_t{config_.camera.fps_num} * format_.fps_den)
        EC_INFO("camera: granted %dx%d at %d/%d fps (asked %dx%d at %d/%d)", format_.width, format_.height,
                format_.fps_num, format_.fps_den, config_.camera.width, config_.camera.height,
                config_.camera.fps_num, config_.camera.fps_den);
    return {};
}

uint64_t Daemon::take_reserve_bytes() const {
    const uint64_t frame = 6 + static_cast<uint64_t>(format_.width) * format_.height;
    const uint64_t max_frames = static_cast<uint64_t>(machine_config(config_).max_frames);
    return max_frames * frame + max_frames * 64 + kStatsMarginBytes;
}

// ---- TakeEffects ----------------------------------------------------------------------------

Status Daemon::begin_take(int64_t) {
    if (!store_) return make_error("storage unavailable: " + store_error_);
    if (!camera_running_) return make_error("the camera is not running");
    auto w = store_->begin_take(take_reserve_bytes());
    if (!w) return w.error();
    media::Y4mInfo info;
    info.width = format_.width;
    info.height = format_.height;
    info.fps_num = format_.fps_num;
    info.fps_den = format_.fps_den;
    info.chroma = media::Chroma::kMono;
    if (Status s = w->start_frames(info); !s) return s;
    // The dense evaluation's storage, the first time a take's settings need it (analysis.flow
    // = dense or a speed cell the patches do not serve); kept for the next takes.
    if (!algo::uses_patch_flow(take_config_.engine) && !dense_storage_) {
        dense_storage_ = std::make_unique<algo::DenseFlowStorage>();
        engine_->set_dense_storage(dense_storage_.get());
    }
    if (algo::Status s = engine_->configure(take_config_.engine); !s) return make_error(s.message());
    writer_.emplace(std::move(w.value()));

    meta_ = {};
    meta_.id = writer_->id();
    meta_.time_utc = store::utc_timestamp_now();
    meta_.width = format_.width;
    meta_.height = format_.height;
    meta_.fps_num = format_.fps_num;
    meta_.fps_den = format_.fps_den;
    meta_.camera = camera_->describe();
    meta_.firmware = run_.version;
    meta_.config = config_to_json(config_);
    drop_event_count_ = 0;
    drops_ = 0;
    have_sequence_ = false;
    take_frames_ = 0;
    status_.frames = 0;
    status_.live_speed_q8 = -1;
    if (Status s = camera_->lock_exposure(true); !s) EC_WARN("camera: cannot lock exposure: %s", s.error().message.c_str());
    EC_INFO("take %u: recording (up to %d frames)", meta_.id, machine_config(config_).max_frames);
    return {};
}

Status Daemon::record_frame(const hal::CameraFrame& frame) {
    if (have_sequence_ && frame.sequence != last_sequence_ + 1) {
        const uint32_t lost = frame.sequence - last_sequence_ - 1;
        drops_ += static_cast<int32_t>(lost);
        if (drop_event_count_ < kMaxDropEvents)
            drop_events_[drop_event_count_++] = {take_frames_, static_cast<int32_t>(lost)};
        EC_WARN("take %u: camera lost %u frame%s before frame %d", meta_.id, lost, lost == 1 ? "" : "s", take_frames_);
    }
    have_sequence_ = true;
    last_sequence_ = frame.sequence;
    if (take_frames_ == 0) first_frame_ns_ = frame.timestamp_ns;
    last_frame_ns_ = frame.timestamp_ns;

    const std::size_t w = static_cast<std::size_t>(format_.width);
    algo::GrayFrame luma = frame.luma;
    if (luma.width != format_.width || luma.height != format_.height)
        return make_error(camera_->describe() + ": a frame of the wrong size arrived");
    if (luma.stride != luma.width) {
        for (int y = 0; y < luma.height; ++y)
            std::memcpy(packed_luma_.data() + static_cast<std::size_t>(y) * w, luma.row(y), w);
        luma = {packed_luma_.data(), luma.width, luma.height, luma.width};
    }
    if (Status s = writer_->write_frame({luma.data, w * static_cast<std::size_t>(luma.height)}); !s) return s;

    algo::FrameOutput out;
    if (algo::Status s = engine_->push(luma, out); s && out.has_speed) {
        status_.live_speed_q8 = out.speed_q8;
        if (handler_) handler_->on_live_frame(out);
        EC_DEBUG("take %u: frame %d speed %.2f px/frame", meta_.id, out.frame, out.speed_q8 / 256.0);
    }
    ++take_frames_;
    status_.frames = take_frames_;
    return {};
}

void Daemon::end_take(StopReason reason, int64_t) {
    (void)camera_->lock_exposure(false);
    meta_.stop_reason = stop_reason_name(reason);
    meta_.frames = take_frames_;
    meta_.drops = drops_;
    meta_.drop_events.assign(drop_events_.begin(), drop_events_.begin() + static_cast<long>(drop_event_count_));
    meta_.recording_ms = (last_frame_ns_ - first_frame_ns_) / hal::kNsPerMs;
    EC_INFO("take %u: stopped (%s) after %d frames; analysing", meta_.id, meta_.stop_reason.c_str(), take_frames_);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        job_requested_ = true;
    }
    if (!inline_analysis_) wake_.notify_one();  // inline: deliver_analysis() runs it
}

void Daemon::discard_take(const std::string& why) {
    (void)camera_->lock_exposure(false);
    EC_WARN("take %u: %s", meta_.id, why.c_str());
    writer_.reset();  // removes the partial take
}

Status Daemon::reject_last_take() {
    if (!store_) return make_error("storage unavailable: " + store_error_);
    auto ids = store_->list();
    if (!ids) return ids.error();
    if (ids->empty()) return make_error("no take to reject");
    const store::TakeId id = ids->back();
    if (Status s = store_->set_rejected(id, true); !s) return s;
    EC_INFO("take %u: marked rejected", id);
    if (handler_) {
        handler_->on_take_changed(id);
        handler_->on_status(status_);
    }
    return {};
}

Status Daemon::recover(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::kCamera:
            if (camera_running_) camera_->stop();
            camera_running_ = false;
            if (Status s = open_camera(); !s) return s;
            return {};
        case ErrorKind::kStorage:
            if (!store_)
                if (Status s = open_store(); !s) return s;
            return store_->check_space(take_reserve_bytes());
        case ErrorKind::kConfig:
        case ErrorKind::kNone: break;
    }
    return make_error("this error does not go away by itself");
}

void Daemon::show(LedPattern pattern, int64_t now_ns) {
    if (pattern != led_driver_.pattern()) EC_DEBUG("led: %s", led_pattern_name(pattern));
    led_driver_.set(pattern, now_ns);
}

void Daemon::state_changed(State state, ErrorKind error, const std::string& detail) {
    status_.state = state;
    status_.error = error;
    status_.error_message = state == State::kError ? detail : std::string();
    if (state == State::kError)
        EC_ERROR("state: error (%s): %s", error_kind_name(error), detail.c_str());
    else
        EC_INFO("state: %s (%s)", state_name(state), detail.c_str());
    char line[200];
    std::snprintf(line, sizeof line, "%s%s%s", state_name(state), state == State::kError ? ": " : "",
                  state == State::kError ? detail.c_str() : "");
    service::status(line);
    if (handler_) handler_->on_status(status_);
}

// ---- analysis -------------------------------------------------------------------------------

Expected<store::TakeId> Daemon::run_analysis() {
    const int64_t t0 = wall_.now_ns();
    if (Status s = writer_->finish_frames(); !s) return s.error();
    auto source = media::Y4mFileSource::open(writer_->frames_path());
    if (!source) return source.error();
    const algo::Status s = algo::analyse_take(*engine_, source.value(), take_config_, *analysis_);
    meta_.analysis_ms = (wall_.now_ns() - t0) / hal::kNsPerMs;
    const double fps = static_cast<double>(format_.fps_num) / format_.fps_den;
    nlohmann::json doc = store::make_analysis_document(
        analysis_to_json(*analysis_, take_config_.engine, {fps, format_.width, format_.height}), meta_);
    if (!s) {
        // The frames are kept whatever happened: the host can analyse them again.
        const std::string why = std::string(s.message()) +
                                (source->last_error().empty() ? "" : " (" + source->last_error() + ")");
        doc["take"]["analysis_error"] = why;
        EC_ERROR("take %u: analysis failed: %s", meta_.id, why.c_str());
    }
    if (Status w = writer_->write_file(store::kAnalysisFile, store::dump_document(doc)); !w) return w.error();
    auto id = writer_->commit();
    writer_.reset();
    if (!id) return id.error();
    if (analysis_->segment_found)
        EC_INFO("take %u: stored, %d frames, gesture frames %d..%d, analysis %lld ms", id.value(), analysis_->frames,
                analysis_->segment.ts, analysis_->segment.te, static_cast<long long>(meta_.analysis_ms));
    else
        EC_INFO("take %u: stored, %d frames, no gesture found, analysis %lld ms", id.value(), analysis_->frames,
                static_cast<long long>(meta_.analysis_ms));
    return id;
}

void Daemon::worker_main() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [this] { return job_requested_ || worker_quit_; });
        if (worker_quit_) return;
        job_requested_ = false;
        lock.unlock();
        auto result = run_analysis();
        lock.lock();
        job_result_.emplace(std::move(result));
        job_done_ = true;
        const uint64_t one = 1;
        (void)!::write(job_fd_.get(), &one, sizeof one);
    }
}

void Daemon::deliver_analysis() {
    if (inline_analysis_ && job_requested_ && machine_.state() == State::kAnalysing) {
        job_requested_ = false;
        auto r = run_analysis();
        job_result_.emplace(std::move(r));
        job_done_ = true;
    }
    std::optional<Expected<store::TakeId>> result;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!job_done_) return;
        job_done_ = false;
        result = std::move(job_result_);
        job_result_.reset();
    }
    if (result->ok()) {
        status_.last_take = result->value();
        if (handler_) handler_->on_take_stored(result->value());
        machine_.on_analysis_done({}, analysis_->segment_found, clock_->now_ns());
    } else {
        machine_.on_analysis_done(result->error(), false, clock_->now_ns());
    }
}

// ---- the loop -------------------------------------------------------------------------------

int64_t Daemon::next_deadline_ns() const {
    int64_t d = std::min({machine_.next_deadline_ns(), debouncer_.next_deadline_ns(), led_driver_.next_change_ns()});
    if (button_) d = std::min(d, button_->next_due_ns());
    if (camera_running_) d = std::min(d, camera_->next_due_ns());
    return d;
}

void Daemon::read_button(int64_t now_ns) {
    if (!button_) return;
    hal::ButtonEdge edges[16];
    for (;;) {
        auto n = button_->read_edges(now_ns, edges);
        if (!n) {
            EC_ERROR("button: %s", n.error().message.c_str());
            return;
        }
        for (std::size_t i = 0; i < n.value(); ++i) debouncer_.edge(edges[i]);
        if (n.value() < std::size(edges)) return;
    }
}

// Without waiting: the button's edges, if its descriptor has any, acted on at once.
void Daemon::serve_button_now() {
    if (!button_ || button_->on_timeline() || button_->wait_fd() < 0) return;  // read in step()
    pollfd p{button_->wait_fd(), POLLIN, 0};
    if (::poll(&p, 1, 0) != 1 || !(p.revents & POLLIN)) return;
    read_button(clock_->now_ns());
    advance_to(clock_->now_ns());
}

void Daemon::step(int64_t t_ns) {
    if (button_ && button_->on_timeline()) read_button(t_ns);
    hal::ButtonEdge e;
    while (debouncer_.poll(t_ns, e)) {
        EC_DEBUG("button: %s", e.pressed ? "pressed" : "released");
        machine_.on_button(e);
        deliver_analysis();
    }
    machine_.tick(t_ns);
    deliver_analysis();
    led_driver_.update(t_ns);
}

void Daemon::advance_to(int64_t t_ns) {
    for (;;) {
        int64_t next = std::min({machine_.next_deadline_ns(), debouncer_.next_deadline_ns(), led_driver_.next_change_ns()});
        if (button_) next = std::min(next, button_->next_due_ns());
        if (next > t_ns) break;
        if (virtual_clock_) virtual_clock_->advance_to(next);
        step(next);
    }
    if (virtual_clock_) virtual_clock_->advance_to(t_ns);
    step(t_ns);
}

void Daemon::pump_camera(int64_t now_ns) {
    // A handful of frames per turn, so that the link and the button are served in between.
    for (int n = 0; n < 8 && camera_running_; ++n) {
        const State before = machine_.state();
        if (run_.probe) run_.probe->before_frame();
        struct ProbeAfter {
            Daemon& d;
            State before;
            ~ProbeAfter() {
                if (d.run_.probe) d.run_.probe->after_frame(before, d.machine_.state(), d.take_frames_);
            }
        } probe_after{*this, before};
        // The button before every frame, not once per turn: a frame can take longer than a
        // click (emulation, a loaded board), and a stop must not wait for a turn of frames
        // that queued up meanwhile (they are not recorded).
        serve_button_now();
        hal::CameraFrame frame;
        auto r = camera_->next_frame(frame);
        if (!r) {
            camera_->stop();
            camera_running_ = false;
            machine_.on_camera_ended(true, r.error().message, now_ns);
            deliver_analysis();
            return;
        }
        if (r.value() == hal::FrameResult::kNotReady) return;
        if (r.value() == hal::FrameResult::kEnded) {
            camera_->stop();
            camera_running_ = false;
            const bool lost = !camera_ends_with_file_;
            camera_finished_ = !lost;
            EC_INFO("camera: %s", camera_->end_reason().c_str());
            machine_.on_camera_ended(lost, camera_->end_reason(), clock_->now_ns());
            deliver_analysis();
            return;
        }
        if (frame.luma.width != format_.width || frame.luma.height != format_.height) {
            // Not the stream the camera granted (a driver reset or a format change under us):
            // the take ends with the frames it has, and the camera is opened again.
            const std::string why = camera_->describe() + ": a " + std::to_string(frame.luma.width) + "x" +
                                    std::to_string(frame.luma.height) + " frame arrived in a " +
                                    std::to_string(format_.width) + "x" + std::to_string(format_.height) + " stream";
            camera_->release(frame);
            camera_->stop();
            camera_running_ = false;
            EC_ERROR("camera: %s", why.c_str());
            machine_.on_camera_ended(true, why, clock_->now_ns());
            deliver_analysis();
            return;
        }
        if (button_) button_->on_frame(frame.timestamp_ns, format_.frame_period_ns());
        // Everything due up to this frame's capture time happens first (button, timers).
        advance_to(std::max(frame.timestamp_ns, virtual_clock_ ? virtual_clock_->now_ns() : frame.timestamp_ns));
        machine_.on_frame(frame);
        if (handler_) {  // the live picture: the take's frame just recorded, else the camera's
            const bool recorded = machine_.state() == State::kRecording && take_frames_ > 0 && have_sequence_ &&
                                  last_sequence_ == frame.sequence;
            handler_->on_camera_frame(frame, recorded ? meta_.id : 0,
                                      recorded ? static_cast<uint32_t>(take_frames_ - 1) : frame.sequence);
        }
        deliver_analysis();
        camera_->release(frame);
        if (virtual_clock_) return;  // one frame per turn: the loop checks the link in between
    }
}

void Daemon::serve_link(short revents) {
    if (!link_ || !handler_) return;
    if (revents & POLLIN) {
        for (int i = 0; i < 16; ++i) {
            auto n = link_->read(link_buffer_);
            if (!n) {
                EC_WARN("link: %s", n.error().message.c_str());
                break;
            }
            if (n.value() == 0) break;
            handler_->on_bytes({link_buffer_.data(), n.value()});
        }
    }
    if ((revents & POLLOUT) && handler_->wants_write()) handler_->on_writable();
}

bool Daemon::simulation_done() const {
    if (!run_.sim || run_.stay) return false;
    const bool camera_done = camera_finished_ || !camera_running_;
    const bool schedule_done = !button_ || button_->schedule_done();
    const State s = machine_.state();
    if (!camera_done || !schedule_done || s == State::kRecording || s == State::kAnalysing) return false;
    if (debouncer_.next_deadline_ns() != hal::kNever) return false;
    return s == State::kError || machine_.next_deadline_ns() == hal::kNever;
}

int Daemon::run() {
    service::ready();
    EC_INFO("easecamd %s ready%s", run_.version.c_str(), virtual_clock_ ? " (simulation, virtual clock)" : "");
    while (!quit_) {
        deliver_analysis();
        if (simulation_done()) break;
        if (shutting_down_ && machine_.state() != State::kAnalysing) break;

        const bool camera_now = camera_running_ && camera_->wait_fd() < 0;
        const int64_t deadline = next_deadline_ns();
        // Inputs the fast simulation jumps to; the LED and error retries run in real time.
        int64_t input_deadline = std::min(debouncer_.next_deadline_ns(), machine_.next_input_deadline_ns());
        if (button_) input_deadline = std::min(input_deadline, button_->next_due_ns());
        int timeout_ms = -1;
        if (camera_now) {
            timeout_ms = 0;
        } else if (virtual_clock_ && input_deadline != hal::kNever) {
            advance_to(input_deadline);
            timeout_ms = 0;
        } else if (deadline != hal::kNever) {
            const int64_t wait = deadline - clock_->now_ns();
            timeout_ms = wait <= 0 ? 0 : static_cast<int>(std::min<int64_t>((wait + hal::kNsPerMs - 1) / hal::kNsPerMs, 60000));
        }
        if (watchdog_due_ns_ != hal::kNever) {
            const int64_t wait = watchdog_due_ns_ - wall_.now_ns();
            const int w = wait <= 0 ? 0 : static_cast<int>((wait + hal::kNsPerMs - 1) / hal::kNsPerMs);
            timeout_ms = timeout_ms < 0 ? w : std::min(timeout_ms, w);
        }

        pollfd fds[5];
        nfds_t nfds = 0;
        const auto add = [&](int fd, short events) {
            if (fd < 0) return -1;
            fds[nfds] = {fd, events, 0};
            return static_cast<int>(nfds++);
        };
        const int i_signal = add(signal_fd_.get(), POLLIN);
        const int i_job = add(job_fd_.get(), POLLIN);
        const int i_camera = camera_running_ ? add(camera_->wait_fd(), POLLIN) : -1;
        const int i_button = button_ ? add(button_->wait_fd(), POLLIN) : -1;
        const int i_link = link_ ? add(link_->fd(), static_cast<short>(POLLIN | (handler_ && handler_->wants_write() ? POLLOUT : 0))) : -1;
        const int64_t wall_before = wall_.now_ns();
        const int r = ::poll(fds, nfds, timeout_ms);
        // Real waiting moves the virtual clock too (serving the link after the recording).
        if (virtual_clock_ && timeout_ms != 0) virtual_clock_->advance_by(wall_.now_ns() - wall_before);
        if (r < 0 && errno != EINTR) {
            EC_ERROR("poll: %s", std::strerror(errno));
            return 1;
        }
        const auto fired = [&](int i) { return r > 0 && i >= 0 && fds[i].revents != 0; };

        if (fired(i_signal)) {
            signalfd_siginfo info{};
            while (::read(signal_fd_.get(), &info, sizeof info) == sizeof info) {
                if (info.ssi_signo == SIGHUP) {
                    EC_INFO("SIGHUP: nothing to reload (restart to apply a new configuration)");
                    continue;
                }
                EC_INFO("%s: stopping", strsignal(static_cast<int>(info.ssi_signo)));
                shutting_down_ = true;
                machine_.shutdown(clock_->now_ns());
                deliver_analysis();
            }
        }
        if (fired(i_job)) {
            uint64_t v = 0;
            (void)!::read(job_fd_.get(), &v, sizeof v);
            deliver_analysis();
        }
        if (fired(i_link)) serve_link(fds[i_link].revents);
        if (fired(i_button)) {  // acted on before the frames that queued up meanwhile
            read_button(clock_->now_ns());
            advance_to(clock_->now_ns());
        }
        if (camera_now || fired(i_camera)) pump_camera(clock_->now_ns());
        advance_to(clock_->now_ns());
        if (watchdog_due_ns_ != hal::kNever && wall_.now_ns() >= watchdog_due_ns_) {
            service::watchdog_ping();
            watchdog_due_ns_ = wall_.now_ns() + watchdog_period_ns_ / 2;
        }
    }
    service::stopping();
    if (machine_.state() == State::kError) {
        EC_ERROR("stopped in error: %s", machine_.error_message().c_str());
        return 1;
    }
    return 0;
}

}  // namespace easecam::firmware
