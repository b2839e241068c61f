#include "take_machine.h"

#include <algorithm>

#include "easecam/common/log.h"

namespace easecam::firmware {

const char* state_name(State s) {
    switch (s) {
        case State::kIdle: return "idle";
        case State::kRecording: return "recording";
        case State::kAnalysing: return "analysing";
        case State::kError: return "error";
    }
    return "?";
}

const char* error_kind_name(ErrorKind k) {
    switch (k) {
        case ErrorKind::kNone: return "none";
        case ErrorKind::kCamera: return "camera";
        case ErrorKind::kStorage: return "storage";
        case ErrorKind::kConfig: return "config";
    }
    return "?";
}

const char* stop_reason_name(StopReason r) {
    switch (r) {
        case StopReason::kButton: return "button";
        case StopReason::kMaxLength: return "max_length";
        case StopReason::kCameraEnd: return "camera_end";
        case StopReason::kCameraLost: return "camera_lost";
        case StopReason::kHost: return "host";
        case StopReason::kShutdown: return "shutdown";
    }
    return "?";
}

namespace {

LedPattern error_pattern(ErrorKind k) {
    switch (k) {
        case ErrorKind::kCamera: return LedPattern::kErrorCamera;
        case ErrorKind::kStorage: return LedPattern::kErrorStorage;
        case ErrorKind::kConfig: return LedPattern::kErrorConfig;
        case ErrorKind::kNone: break;
    }
    return LedPattern::kOff;
}

}  // namespace

void TakeMachine::enter(State s, const std::string& detail, int64_t now_ns) {
    const State before = state_;
    state_ = s;
    if (s != State::kError) {
        error_ = ErrorKind::kNone;
        error_message_.clear();
        retry_at_ = hal::kNever;
    }
    switch (s) {
        case State::kIdle:  // the LED keeps any acknowledgement it is showing
            if (before == State::kError) effects_.show(LedPattern::kOff, now_ns);
            break;
        case State::kRecording: effects_.show(LedPattern::kOn, now_ns); break;
        case State::kAnalysing: effects_.show(LedPattern::kBlink, now_ns); break;
        case State::kError: effects_.show(error_pattern(error_), now_ns); break;
    }
    effects_.state_changed(s, error_, detail);
}

void TakeMachine::start(int64_t now_ns) {
    effects_.show(LedPattern::kOff, now_ns);
    enter(State::kIdle, "ready", now_ns);
}

void TakeMachine::fail(ErrorKind kind, const std::string& message, int64_t now_ns) {
    if (state_ == State::kRecording) {
        effects_.discard_take(message);
        frames_ = 0;
    }
    error_ = kind;
    error_message_ = message;
    retry_at_ = now_ns + config_.retry_ns;
    if (kind == ErrorKind::kCamera) camera_ok_ = false;
    enter(State::kError, message, now_ns);
}

void TakeMachine::begin(int64_t now_ns, const char* how) {
    if (!camera_ok_) {
        EC_WARN("no take: the camera is not available");
        return;
    }
    if (Status s = effects_.begin_take(now_ns); !s) {
        fail(ErrorKind::kStorage, s.error().message, now_ns);
        return;
    }
    frames_ = 0;
    camera_lost_in_take_ = false;
    enter(State::kRecording, how, now_ns);
}

void TakeMachine::stop(StopReason reason, int64_t now_ns) {
    if (frames_ < config_.min_frames) {
        effects_.discard_take("take too short (" + std::to_string(frames_) + " frames, at least " +
                              std::to_string(config_.min_frames) + " needed): discarded");
        effects_.show(LedPattern::kOff, now_ns);
        enter(State::kIdle, "take discarded", now_ns);
        if (camera_lost_in_take_) fail(ErrorKind::kCamera, camera_lost_reason_, now_ns);
        return;
    }
    effects_.end_take(reason, now_ns);
    enter(State::kAnalysing, stop_reason_name(reason), now_ns);
}

void TakeMachine::recovered(int64_t now_ns) {
    if (error_ == ErrorKind::kCamera) camera_ok_ = true;
    enter(State::kIdle, "recovered", now_ns);  // the LED goes off on leaving the error
}

void TakeMachine::on_button(const hal::ButtonEdge& edge) {
    const int64_t t = edge.timestamp_ns;
    if (edge.pressed) {
        pressed_ = true;
        consumed_ = false;
        press_ns_ = t;
        switch (state_) {
            case State::kRecording:
                consumed_ = true;
                stop(StopReason::kButton, t);
                break;
            case State::kAnalysing:
                consumed_ = true;
                EC_INFO("button: busy analysing the last take");
                break;
            case State::kIdle:
            case State::kError: break;  // decided on release (short) or by tick() (long)
        }
        return;
    }
    if (!pressed_) return;
    pressed_ = false;
    if (consumed_) return;
    // A short press.
    if (state_ == State::kIdle) {
        begin(t, "button");
    } else if (state_ == State::kError) {
        if (Status s = effects_.recover(error_); s) recovered(t);
        else EC_WARN("still in error: %s", s.error().message.c_str());
    }
}

void TakeMachine::on_frame(const hal::CameraFrame& frame) {
    if (state_ != State::kRecording) return;
    if (Status s = effects_.record_frame(frame); !s) {
        fail(ErrorKind::kStorage, s.error().message, frame.timestamp_ns);
        return;
    }
    if (++frames_ >= config_.max_frames) stop(StopReason::kMaxLength, frame.timestamp_ns);
}

void TakeMachine::on_camera_ended(bool lost, const std::string& reason, int64_t now_ns) {
    camera_ok_ = false;
    if (state_ == State::kRecording) {
        camera_lost_in_take_ = lost;
        camera_lost_reason_ = reason;  // reported once the take is stored
        stop(lost ? StopReason::kCameraLost : StopReason::kCameraEnd, now_ns);
        return;
    }
    if (lost && state_ != State::kAnalysing) fail(ErrorKind::kCamera, reason, now_ns);
}

void TakeMachine::on_camera_ready(int64_t now_ns) {
    camera_ok_ = true;
    if (state_ == State::kError && error_ == ErrorKind::kCamera) enter(State::kIdle, "camera back", now_ns);
}

void TakeMachine::on_analysis_done(const Status& result, bool gesture_found, int64_t now_ns) {
    if (state_ != State::kAnalysing) return;
    frames_ = 0;
    if (!result) {
        fail(ErrorKind::kStorage, result.error().message, now_ns);
        return;
    }
    effects_.show(gesture_found ? LedPattern::kStored : LedPattern::kNoGesture, now_ns);
    enter(State::kIdle, gesture_found ? "stored" : "stored, no gesture found", now_ns);
    if (camera_lost_in_take_) fail(ErrorKind::kCamera, camera_lost_reason_, now_ns);
}

Status TakeMachine::request_start(int64_t now_ns) {
    if (state_ == State::kRecording) return make_error("a take is already recording");
    if (state_ == State::kAnalysing) return make_error("busy analysing the last take");
    if (state_ == State::kError) {
        if (Status s = effects_.recover(error_); !s) return make_error("in error: " + s.error().message);
        recovered(now_ns);
    }
    if (!camera_ok_) return make_error("the camera is not available");
    begin(now_ns, "host");
    if (state_ != State::kRecording) return make_error(error_message_.empty() ? "the take did not start" : error_message_);
    return {};
}

Status TakeMachine::request_stop(int64_t now_ns) {
    if (state_ != State::kRecording) return make_error("no take is recording");
    stop(StopReason::kHost, now_ns);
    return {};
}

void TakeMachine::shutdown(int64_t now_ns) {
    if (state_ == State::kRecording) stop(StopReason::kShutdown, now_ns);
}

void TakeMachine::tick(int64_t now_ns) {
    if (pressed_ && !consumed_ && now_ns - press_ns_ >= config_.long_press_ns &&
        (state_ == State::kIdle || state_ == State::kError)) {
        consumed_ = true;
        if (Status s = effects_.reject_last_take(); s) effects_.show(LedPattern::kRejected, now_ns);
        else EC_WARN("long press: %s", s.error().message.c_str());
    }
    if (state_ == State::kError && now_ns >= retry_at_) {
        if (Status s = effects_.recover(error_); s) {
            recovered(now_ns);
        } else {
            retry_at_ = now_ns + config_.retry_ns;
            if (s.error().message != error_message_) {
                error_message_ = s.error().message;
                EC_WARN("%s", error_message_.c_str());
            }
        }
    }
}

int64_t TakeMachine::next_deadline_ns() const {
    int64_t d = hal::kNever;
    if (pressed_ && !consumed_ && (state_ == State::kIdle || state_ == State::kError))
        d = press_ns_ + config_.long_press_ns;
    if (state_ == State::kError) d = std::min(d, retry_at_);
    return d;
}

}  // namespace easecam::firmware

namespace easecam::firmware {

int64_t TakeMachine::next_input_deadline_ns() const {
    if (pressed_ && !consumed_ && (state_ == State::kIdle || state_ == State::kError))
        return press_ns_ + config_.long_press_ns;
    return hal::kNever;
}

}  // namespace easecam::firmware
