// Small FrameSource adapters for the evaluation.
#pragma once

#include "easecam/algo/analysis.h"

namespace easecam::eval {

// The first `count` frames of another source.
class PrefixSource final : public algo::FrameSource {
public:
    PrefixSource(algo::FrameSource& inner, int count)
        : inner_(inner), count_(count < inner.frame_count() ? count : inner.frame_count()) {}
    int frame_count() const override { return count_; }
    algo::Status frame(int index, algo::GrayFrame& out) override {
        if (index < 0 || index >= count_) return {algo::StatusCode::kInvalidArgument, "frame index out of range"};
        return inner_.frame(index, out);
    }

private:
    algo::FrameSource& inner_;
    int count_;
};

}  // namespace easecam::eval
