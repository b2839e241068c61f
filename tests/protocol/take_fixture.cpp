#include "protocol/take_fixture.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/analysis_json.h"

#include <CppUTest/TestHarness.h>

namespace easecam::test {

store::TakeId make_fixture_take(store::TakeStore& st, const FixtureTake& spec) {
    auto w = st.begin_take(64ull << 20);
    CHECK_TRUE_TEXT(w.ok(), w.ok() ? "" : w.error().message.c_str());
    media::Y4mInfo info;
    info.width = spec.width;
    info.height = spec.height;
    info.fps_num = 30;
    info.fps_den = 1;
    info.chroma = media::Chroma::kMono;
    if (spec.with_frames) {
        CHECK(w->start_frames(info).ok());
        std::vector<uint8_t> luma(std::size_t(spec.width) * std::size_t(spec.height));
        uint32_t x = 2463534242u + spec.seed;
        for (int f = 0; f < spec.frames; ++f) {
            for (auto& b : luma) {  // noise: every byte value, zeros included, for COBS
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                b = static_cast<uint8_t>(x);
            }
            CHECK(w->write_frame(luma).ok());
        }
        CHECK(w->finish_frames().ok());
    }
    auto a = std::make_unique<algo::TakeAnalysis>();
    a->frames = spec.frames;
    for (int t = 2; t < spec.frames - 2; ++t) {
        const auto i = static_cast<std::size_t>(t);
        const int bell = t > 10 && t < 30 ? (20 - std::abs(t - 20)) * 40 : 0;
        a->speed_q8[i] = 80 + bell + spec.seed;
        a->speed_valid[i] = 1;
        a->marker[i] = {(20 + t / 2) * algo::kOneQ8, 24 * algo::kOneQ8};
    }
    a->offset_q8 = 80;
    // The segment must be frames of the take (the reader checks): 10..30, cut to a short take.
    const int ts = std::min(10, spec.frames / 4);
    const int te = std::min(30, spec.frames - 1);
    a->segment_found = true;
    a->segment = {ts, te};
    a->timing_count = te - ts;
    for (int i = 0; i < a->timing_count; ++i) a->timing_q30[std::size_t(i)] = algo::kOneQ30 / a->timing_count;
    a->gesture_count = 1;
    a->gestures[0] = {ts, te};
    a->marker_frame = 2;
    algo::EngineConfig engine;
    engine.width = spec.width;
    engine.height = spec.height;
    store::TakeMeta meta;
    meta.id = w->id();
    meta.time_utc = store::utc_timestamp_now();
    meta.width = spec.width;
    meta.height = spec.height;
    meta.fps_num = 30;
    meta.fps_den = 1;
    meta.frames = spec.frames;
    meta.rejected = spec.rejected;
    meta.stop_reason = "button";
    meta.camera = "test";
    meta.firmware = "test";
    auto doc = store::make_analysis_document(analysis_to_json(*a, engine, {30.0, spec.width, spec.height}), meta);
    CHECK(w->write_file(store::kAnalysisFile, store::dump_document(doc)).ok());
    auto id = w->commit();
    CHECK_TRUE_TEXT(id.ok(), id.ok() ? "" : id.error().message.c_str());
    return id.value();
}

}  // namespace easecam::test
