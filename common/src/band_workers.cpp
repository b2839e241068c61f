#include "easecam/common/band_workers.h"

namespace easecam {

BandWorkers::BandWorkers(int threads) : threads_(threads < 1 ? 1 : threads > kMaxThreads ? kMaxThreads : threads) {
    pool_.reserve(static_cast<std::size_t>(threads_ - 1));
    for (int i = 1; i < threads_; ++i) pool_.emplace_back([this] { work(); });
}

int BandWorkers::resolve(int requested) {
    if (requested > 0) return requested > kMaxThreads ? kMaxThreads : requested;
    const unsigned cores = std::thread::hardware_concurrency();  // 0 when unknown
    return cores == 0 ? 1 : cores > static_cast<unsigned>(kAutoThreads) ? kAutoThreads : static_cast<int>(cores);
}

BandWorkers::~BandWorkers() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : pool_) t.join();
}

bool BandWorkers::take_band(int& band) {
    if (job_ == nullptr || next_band_ >= bands_) return false;
    band = next_band_++;
    ++running_;
    return true;
}

void BandWorkers::run(int bands, Job job, void* context) {
    if (bands <= 0) return;
    if (pool_.empty() || bands == 1) {
        for (int b = 0; b < bands; ++b) job(context, b);
        return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    job_ = job;
    context_ = context;
    bands_ = bands;
    next_band_ = 0;
    ++generation_;
    lock.unlock();
    wake_.notify_all();
    // The caller takes bands too, then waits for the ones the workers took.
    lock.lock();
    int band = 0;
    while (take_band(band)) {
        lock.unlock();
        job(context, band);
        lock.lock();
        --running_;
    }
    done_.wait(lock, [this] { return running_ == 0; });
    job_ = nullptr;
}

void BandWorkers::work() {
    uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
        if (stopping_) return;
        seen = generation_;
        int band = 0;
        while (take_band(band)) {
            const Job job = job_;
            void* const context = context_;
            lock.unlock();
            job(context, band);
            lock.lock();
            if (--running_ == 0 && next_band_ >= bands_) done_.notify_one();
        }
    }
}

}  // namespace easecam
