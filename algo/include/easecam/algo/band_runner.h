// The seam through which a caller lends the engine its threads. algo/ starts none and makes no
// OS call: it cuts a pyramid level's patches into bands of rows and asks the runner to run them.
// A band reads the level's inputs and writes only its own patches, so the result is the same bit
// for bit whatever the number of bands, their order or their parallelism.
#pragma once

namespace easecam::algo {

class BandRunner {
public:
    using Job = void (*)(void* context, int band);
    // Runs job(context, b) once for every b in 0..bands-1 and returns when all have returned.
    // Called on the per-frame path: it must not allocate.
    virtual void run(int bands, Job job, void* context) = 0;
    // How many bands can run at once (>= 1): a level is cut into at most this many.
    virtual int concurrency() const = 0;

protected:
    ~BandRunner() = default;
};

}  // namespace easecam::algo
