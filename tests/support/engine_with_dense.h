// A speed engine lent the dense evaluation's storage, both on the heap: what the tests, the
// evaluation and the benchmarks use, since they run both evaluations and read flow().
#pragma once

#include <memory>

#include "easecam/algo/engine.h"

namespace easecam::test {

class EngineWithDense {
public:
    EngineWithDense()
        : dense_(std::make_unique<algo::DenseFlowStorage>()), engine_(std::make_unique<algo::SpeedEngine>()) {
        engine_->set_dense_storage(dense_.get());
    }
    algo::SpeedEngine& operator*() { return *engine_; }
    algo::SpeedEngine* operator->() { return engine_.get(); }

private:
    std::unique_ptr<algo::DenseFlowStorage> dense_;  // declared first: outlives the engine
    std::unique_ptr<algo::SpeedEngine> engine_;
};

}  // namespace easecam::test
