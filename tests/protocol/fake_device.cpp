#include "protocol/fake_device.h"

#include <algorithm>

namespace easecam::test {

namespace proto = easecam::protocol;

FakeControl::FakeControl() {
    for (const auto& e : sample_config()) {
        config.emplace_back(std::string(e.key), std::string(e.value));
        help.emplace_back(e.help);
    }
}

proto::ConfigEntry FakeControl::config_entry(uint16_t index) const {
    return {config[index].first, config[index].second, help[index]};
}

proto::ErrorCode FakeControl::config_set(std::string_view key, std::string_view value, firmware::ErrorText& why) {
    for (auto& [k, v] : config) {
        if (k != key) continue;
        if (key == "fps" && (value.size() > 3 || value.empty() || std::stoi(std::string(value)) < 10 ||
                             std::stoi(std::string(value)) > 120)) {
            why.set("fps must be 10..120, not '%.*s'", int(value.size()), value.data());
            return proto::ErrorCode::kBadValue;
        }
        v = std::string(value);
        return proto::ErrorCode::kOk;
    }
    why.set("no configuration key '%.*s'", int(key.size()), key.data());
    return proto::ErrorCode::kNotFound;
}

proto::ErrorCode FakeControl::record(proto::RecordAction action, uint32_t& take_id, firmware::ErrorText& why) {
    ++records;
    const bool start = action == proto::RecordAction::kStart;
    if (refuse_invalid && start == (state_now == proto::DeviceState::kRecording)) {
        why.set(start ? "already recording take %u" : "not recording (take %u)", unsigned(active));
        return proto::ErrorCode::kInvalidState;
    }
    state_now = start ? proto::DeviceState::kRecording : proto::DeviceState::kAnalysing;
    take_id = active;
    return proto::ErrorCode::kOk;
}

FakeCatalog::FakeCatalog()
    : speed(sample_speed_q8()), marker(sample_marker_q8()), timing(sample_timing_q30()),
      frames_file(sample_frames_file()) {
    files41 = {{"analysis.json", 5123, 0x1234ABCDu}, {"frames.y4m", 65546, 0xDEADBEEFu}};
    firmware::CatalogTake a;
    a.summary = sample_take_summary(0);
    a.timing_count = 65;
    a.gesture_count = 1;
    a.analysis_flags = proto::kOffsetAutomatic | proto::kMarkerAutomatic;
    a.marker_frame = 28;
    a.files = files41;
    firmware::CatalogTake b;
    b.summary = sample_take_summary(1);
    takes = {a, b};
}

const firmware::CatalogTake* FakeCatalog::take_at(uint32_t index) const {
    return index < takes.size() ? &takes[index] : nullptr;
}

const firmware::CatalogTake* FakeCatalog::find(uint32_t id) const {
    for (const auto& t : takes)
        if (t.summary.id == id) return &t;
    return nullptr;
}

bool FakeCatalog::series(uint32_t id, proto::SeriesKind kind, std::span<const int32_t>& values) const {
    if (id != 41) return false;
    values = kind == proto::SeriesKind::kSpeed ? std::span<const int32_t>(speed)
             : kind == proto::SeriesKind::kMarker ? std::span<const int32_t>(marker)
                                                  : std::span<const int32_t>(timing);
    return true;
}

proto::ErrorCode FakeCatalog::read_file(uint32_t id, std::string_view name, uint64_t offset, std::span<uint8_t> out,
                                        uint64_t& total, std::size_t& got, firmware::ErrorText& why) {
    if (id != 41 || name != "frames.y4m") {
        why.set("take %u has no file '%.*s'", unsigned(id), int(name.size()), name.data());
        return proto::ErrorCode::kNotFound;
    }
    total = frames_file.size();
    got = offset >= total ? 0 : std::min<std::size_t>(out.size(), std::size_t(total - offset));
    std::copy_n(frames_file.begin() + long(offset), got, out.begin());
    return proto::ErrorCode::kOk;
}

proto::ErrorCode FakeCatalog::remove(uint32_t id, firmware::ErrorText& why) {
    auto it = std::find_if(takes.begin(), takes.end(), [&](const auto& t) { return t.summary.id == id; });
    if (it == takes.end()) {
        why.set("no take %u on the device", unsigned(id));
        return proto::ErrorCode::kNotFound;
    }
    ++removes;
    takes.erase(it);
    return proto::ErrorCode::kOk;
}

}  // namespace easecam::test
