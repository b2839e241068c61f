#include "fuzz_device.h"

#include <array>
#include <filesystem>

#include "easecam/algo/analysis.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/analysis_json.h"
#include "fuzz_support.h"

namespace easecam::fuzz {

namespace fs = std::filesystem;

store::TakeStore& FakeDevice::fresh_store() {
    if (store_ && store_->list() && store_->list()->size() == 2) return *store_;
    store_.reset();
    const std::string root = scratch_dir() + "/device-store";
    std::error_code ec;
    fs::remove_all(root, ec);
    auto s = store::TakeStore::open(root, {.min_free_bytes = 0});
    if (!s) __builtin_trap();
    store_ = std::make_unique<store::TakeStore>(std::move(s.value()));
    add_take(true);
    add_take(false);
    return *store_;
}

firmware::ConfigSetResult FakeDevice::set_config(std::string_view key, std::string_view value) {
    using Outcome = firmware::ConfigSetResult::Outcome;
    const firmware::ConfigChange change = firmware::ConfigStack::fixed(config_).change(key, value);
    firmware::ConfigSetResult r;
    r.message = change.message;
    switch (change.refusal) {
        case firmware::ConfigRefusal::kNone:
            r.outcome = Outcome::kIoError;
            r.message = "this device saves no change";
            break;
        case firmware::ConfigRefusal::kUnknownKey: r.outcome = Outcome::kUnknownKey; break;
        case firmware::ConfigRefusal::kBadValue: r.outcome = Outcome::kBadValue; break;
        case firmware::ConfigRefusal::kNotOverLink: r.outcome = Outcome::kNotOverLink; break;
    }
    return r;
}

Status FakeDevice::record(firmware::State to) {
    if (refuse_record) return make_error("refused (fuzz)");
    status_now.state = to;
    return {};
}

void FakeDevice::add_take(bool frames) {
    auto w = store_->begin_take(1 << 20);
    if (!w) __builtin_trap();
    constexpr int kW = 16, kH = 12, kFrames = 12;
    media::Y4mInfo info;
    info.width = kW;
    info.height = kH;
    info.fps_num = 30;
    info.fps_den = 1;
    info.chroma = media::Chroma::kMono;
    if (frames) {
        std::array<uint8_t, kW * kH> luma{};
        if (!w->start_frames(info)) __builtin_trap();
        for (int f = 0; f < kFrames; ++f) {
            for (std::size_t i = 0; i < luma.size(); ++i) luma[i] = static_cast<uint8_t>(i * 7 + f);
            if (!w->write_frame(luma)) __builtin_trap();
        }
        if (!w->finish_frames()) __builtin_trap();
    }
    auto a = std::make_unique<algo::TakeAnalysis>();
    a->frames = kFrames;
    for (int t = 2; t < kFrames - 2; ++t) {
        a->speed_q8[std::size_t(t)] = 100 + 40 * t;
        a->speed_valid[std::size_t(t)] = 1;
        a->marker[std::size_t(t)] = {8 * algo::kOneQ8, 6 * algo::kOneQ8};
    }
    a->segment_found = true;
    a->segment = {2, 9};
    a->timing_count = 7;
    for (int i = 0; i < 7; ++i) a->timing_q30[std::size_t(i)] = algo::kOneQ30 / 7;
    algo::EngineConfig engine;
    engine.width = kW;
    engine.height = kH;
    store::TakeMeta meta;
    meta.id = w->id();
    meta.time_utc = "2026-01-01T10:00:00.000Z";
    meta.width = kW;
    meta.height = kH;
    meta.fps_num = 30;
    meta.fps_den = 1;
    meta.frames = kFrames;
    meta.stop_reason = "button";
    meta.camera = "fuzz";
    meta.firmware = "fuzz";
    auto doc = store::make_analysis_document(analysis_to_json(*a, engine, {30.0, kW, kH}), meta);
    if (!w->write_file(store::kAnalysisFile, store::dump_document(doc)) || !w->commit()) __builtin_trap();
}

}  // namespace easecam::fuzz
