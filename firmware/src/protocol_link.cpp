// The serial protocol's device side in easecamd: make_link_handler() answers the host
// with link_server.h over the daemon's hal::Link, its takes from the daemon's store
// (take_catalog.h). Output is queued in a fixed ring and written as the link takes it
// (the link never blocks the loop); a frame that does not fit is dropped, the host repeats.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "config.h"
#include "device_link.h"
#include "easecam/common/log.h"
#include "link_server.h"
#include "take_catalog.h"

#ifndef EASECAM_LINK_VERSION
#define EASECAM_LINK_VERSION "0"
#endif

namespace easecam::firmware {

namespace proto = easecam::protocol;

namespace {

std::string first_line_of(const char* path) {
    const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return {};
    char buf[128];
    const ssize_t n = ::read(fd, buf, sizeof buf - 1);
    ::close(fd);
    if (n <= 0) return {};
    std::string s(buf, static_cast<std::size_t>(n));
    s = s.substr(0, s.find_first_of(std::string("\n\0", 2)));
    return s;
}

// The board's serial number (Raspberry Pi device tree), else the machine id.
std::string device_serial() {
    std::string s = first_line_of("/proc/device-tree/serial-number");
    if (s.empty()) s = first_line_of("/etc/machine-id").substr(0, 12);
    return s.empty() ? "unknown" : s;
}

proto::DeviceState state_of(State s) {
    switch (s) {
        case State::kIdle: return proto::DeviceState::kIdle;
        case State::kRecording: return proto::DeviceState::kRecording;
        case State::kAnalysing: return proto::DeviceState::kAnalysing;
        case State::kError: return proto::DeviceState::kFault;
    }
    return proto::DeviceState::kFault;
}

class ProtocolLinkHandler final : public LinkHandler, private LinkControl, private TakeCatalog, private ByteSink {
public:
    ProtocolLinkHandler(DeviceControl& device, hal::Link& link)
        : device_(device), link_(link), serial_(device_serial()),
          model_(device.config().camera.backend == CameraBackend::kRecorded ? "easecam-sim" : "easecam"),
          identity_{EASECAM_LINK_VERSION, serial_, model_}, server_(identity_, *this, *this, *this) {
        load_config();
        open_catalog();
    }

    void on_bytes(std::span<const uint8_t> bytes) override {
        // The store may have opened after this handler was made (the daemon opens the link
        // first): a request is always answered from the store in force now.
        open_catalog();
        const uint64_t now = now_ms();
        server_.on_bytes(bytes, now);
        server_.poll(now);
        flush();
    }
    void on_writable() override { flush(); }
    bool wants_write() const override { return out_len_ > 0; }
    void on_live_frame(const algo::FrameOutput& out) override {
        server_.publish_live({active_take(), static_cast<uint32_t>(out.frame), out.speed_q8, out.marker.x_q8,
                              out.marker.y_q8, out.marker_placed, out.reliable_permille},
                             now_ms());
        flush();
    }
    void on_camera_frame(const hal::CameraFrame& f, uint32_t take_id, uint32_t frame_index) override {
        const uint64_t capture_ms = static_cast<uint64_t>(std::max<int64_t>(f.timestamp_ns, 0) / 1000000);
        server_.publish_picture({f.luma.data, f.luma.width, f.luma.height, f.luma.stride, capture_ms, take_id, frame_index},
                                now_ms());
        flush();
    }
    void on_status(const DeviceStatus&) override {
        open_catalog();
        server_.poll(now_ms());
        flush();
    }
    void on_take_stored(store::TakeId) override { refresh_catalog(); }
    // A rejected take's analysis.json and MANIFEST were rewritten: the old sizes and CRCs made
    // every pull of it fail ("file shorter than its manifest") until a restart.
    void on_take_changed(store::TakeId) override { refresh_catalog(); }

private:
    uint64_t now_ms() const { return static_cast<uint64_t>(std::max<int64_t>(device_.now_ns(), 0) / 1000000); }

    void refresh_catalog() {
        if (!open_catalog() && catalog_) {
            if (Status s = catalog_->refresh(); !s) EC_WARN("link: cannot list the takes: %s", s.error().message.c_str());
        }
    }

    // True when it (re)made the catalog now.
    bool open_catalog() {
        store::TakeStore* st = device_.store();
        if (!st || (catalog_ && store_ == st)) return false;
        store_ = st;
        catalog_.emplace(*st);
        if (Status s = catalog_->refresh(); !s) EC_WARN("link: cannot list the takes: %s", s.error().message.c_str());
        for (const auto& p : catalog_->problems()) EC_WARN("link: take left out: %s", p.c_str());
        return true;
    }

    // ---- ByteSink: a fixed ring, drained as the link takes bytes ----
    bool write(std::span<const uint8_t> bytes) override {
        if (bytes.size() > out_.size() - out_len_) {
            EC_DEBUG("link: output full, %zu bytes dropped", bytes.size());
            return false;
        }
        for (uint8_t b : bytes) out_[(out_head_ + out_len_++) % out_.size()] = b;
        flush();
        return true;
    }
    std::size_t queued_bytes() const override { return out_len_; }
    void flush() {
        while (out_len_ > 0) {
            const std::size_t run = std::min(out_len_, out_.size() - out_head_);
            auto n = link_.write({out_.data() + out_head_, run});
            if (!n) {
                EC_WARN("link: %s", n.error().message.c_str());
                out_len_ = 0;  // the host went away; it repeats what it still wants
                return;
            }
            if (n.value() == 0) return;  // full: the loop calls on_writable()
            out_head_ = (out_head_ + n.value()) % out_.size();
            out_len_ -= n.value();
        }
    }

    // ---- LinkControl ----
    proto::DeviceState state() const override { return state_of(device_.status().state); }
    uint32_t active_take() const override {
        // begin_take() claims the store's next id: while a take is open it is next_id() - 1.
        const State s = device_.status().state;
        store::TakeStore* st = const_cast<DeviceControl&>(device_).store();
        return (s == State::kRecording || s == State::kAnalysing) && st ? st->next_id() - 1 : 0;
    }
    uint16_t config_count() const override { return static_cast<uint16_t>(config_.size()); }
    proto::ConfigEntry config_entry(uint16_t index) const override {
        const ConfigText& c = config_[index];
        return {c.key, c.value, c.help};
    }
    proto::ErrorCode config_set(std::string_view key, std::string_view value, proto::ConfigApplies& applies,
                                ErrorText& why) override {
        const ConfigSetResult r = device_.set_config(key, value);
        using Outcome = ConfigSetResult::Outcome;
        if (r.outcome != Outcome::kDone) why.set("%s", r.message.c_str());
        switch (r.outcome) {
            case Outcome::kDone: break;
            case Outcome::kUnknownKey: return proto::ErrorCode::kNotFound;
            case Outcome::kBadValue: return proto::ErrorCode::kBadValue;
            case Outcome::kNotOverLink: return proto::ErrorCode::kInvalidState;
            case Outcome::kBusy: return proto::ErrorCode::kBusy;
            case Outcome::kIoError: return proto::ErrorCode::kIoError;
        }
        applies = r.apply == ConfigApply::kNow       ? proto::ConfigApplies::kNow
                  : r.apply == ConfigApply::kNextTake ? proto::ConfigApplies::kNextTake
                                                      : proto::ConfigApplies::kRestart;
        load_config();
        return proto::ErrorCode::kOk;
    }

    // The configuration as CONFIG shows it: the saved value of each key, with its help, and
    // the value in force while a saved change waits for a restart. Rebuilt after each change.
    void load_config() {
        const nlohmann::json saved = config_to_json(device_.saved_config());
        const nlohmann::json running = config_to_json(device_.config());
        const std::vector<Setting> left_out_settings = device_.settings_not_in_force();
        const auto text = [](const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
        config_.clear();
        for (auto it = saved.begin(); it != saved.end(); ++it) {
            ConfigText c{it.key(), text(*it), std::string(config_help(it.key()))};
            const std::string now = text(running.at(it.key()));
            if (now != c.value) c.help += " [in force until easecamd restarts: " + now + "]";
            for (const Setting& left_out : left_out_settings)
                if (left_out.key == c.key)
                    c.help += " [saved " + left_out.value + " failed at start: easecamd runs the last working settings]";
            if (c.help.size() > 255) c.help.resize(255);
            config_.push_back(std::move(c));
        }
    }
    proto::ErrorCode record(proto::RecordAction action, uint32_t& take_id, ErrorText& why) override {
        const bool start = action == proto::RecordAction::kStart;
        const uint32_t before = active_take();
        Status s = start ? device_.request_start() : device_.request_stop();
        if (!s) {
            why.set("%s", s.error().message.c_str());
            return proto::ErrorCode::kInvalidState;
        }
        take_id = start ? active_take() : before;
        return proto::ErrorCode::kOk;
    }

    // ---- TakeCatalog: the store's, or none while the store cannot be opened ----
    uint32_t take_count() const override { return catalog_ ? catalog_->take_count() : 0; }
    const CatalogTake* take_at(uint32_t index) const override { return catalog_ ? catalog_->take_at(index) : nullptr; }
    const CatalogTake* find(uint32_t id) const override { return catalog_ ? catalog_->find(id) : nullptr; }
    bool series(uint32_t id, proto::SeriesKind kind, std::span<const int32_t>& values) const override {
        return catalog_ && catalog_->series(id, kind, values);
    }
    proto::ErrorCode read_file(uint32_t id, std::string_view name, uint64_t offset, std::span<uint8_t> out,
                               uint64_t& total, std::size_t& got, ErrorText& why) override {
        if (!catalog_) return no_store(why);
        return catalog_->read_file(id, name, offset, out, total, got, why);
    }
    proto::ErrorCode remove(uint32_t id, ErrorText& why) override {
        if (!catalog_) return no_store(why);
        return catalog_->remove(id, why);
    }
    StorageSpace space() const override { return catalog_ ? catalog_->space() : StorageSpace{}; }
    proto::ErrorCode no_store(ErrorText& why) const {
        why.set("the take store is not available: %s", device_.status().error_message.c_str());
        return proto::ErrorCode::kIoError;
    }

    DeviceControl& device_;
    hal::Link& link_;
    std::string serial_;
    std::string model_;
    DeviceIdentity identity_;
    struct ConfigText {
        std::string key, value, help;
    };
    std::vector<ConfigText> config_;
    store::TakeStore* store_ = nullptr;
    std::optional<StoreCatalog> catalog_;
    LinkServer server_;
    std::array<uint8_t, 64 * 1024> out_{};
    std::size_t out_head_ = 0;
    std::size_t out_len_ = 0;
};

}  // namespace

std::unique_ptr<LinkHandler> make_link_handler(DeviceControl& device, hal::Link& link) {
    return std::make_unique<ProtocolLinkHandler>(device, link);
}

}  // namespace easecam::firmware
