// Threads for the engine's bands (algo::BandRunner): a fixed pool started once, the caller's
// thread working alongside it. algo/ cuts the work; this owns the threads, so algo/ stays free of
// OS calls. run() does not allocate (it is called on the per-frame path).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "easecam/algo/band_runner.h"

namespace easecam {

class BandWorkers final : public algo::BandRunner {
public:
    // `threads` in all, the caller's included (1: every band runs on the caller's thread).
    // Clamped to 1..kMaxThreads.
    explicit BandWorkers(int threads);
    ~BandWorkers();
    BandWorkers(const BandWorkers&) = delete;
    BandWorkers& operator=(const BandWorkers&) = delete;

    static constexpr int kMaxThreads = 16;
    // `requested` threads, or for 0 one per core of this machine up to kAutoThreads.
    static int resolve(int requested);
    static constexpr int kAutoThreads = 4;

    void run(int bands, Job job, void* context) override;
    int concurrency() const override { return threads_; }

private:
    void work();
    bool take_band(int& band);  // under mutex_

    int threads_ = 1;
    std::vector<std::thread> pool_;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::condition_variable done_;
    Job job_ = nullptr;
    void* context_ = nullptr;
    int bands_ = 0;
    int next_band_ = 0;
    int running_ = 0;          // bands taken and not yet finished
    uint64_t generation_ = 0;  // one per run()
    bool stopping_ = false;
};

}  // namespace easecam
