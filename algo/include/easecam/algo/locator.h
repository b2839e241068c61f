// Finds where the hand is: the strongest coherent motion in a full-frame flow field (level 1).
// "Coherent" means the vectors in a window-sized box add up: the score of a box is the length
// of the mean flow vector in it, so noise (random directions) cancels and a moving hand wins.
// Only reliable vectors count (the others weigh zero): a moving shadow's edge reads as motion at
// coarse scales, but its vectors there are mostly flagged unreliable, while a hand's are not.
#pragma once

#include <array>
#include <cstdint>

#include "easecam/algo/capacity.h"
#include "easecam/algo/flow.h"
#include "easecam/algo/image.h"
#include "easecam/algo/pyramid.h"

namespace easecam::algo {

struct LocatorResult {
    int32_t score_q8 = 0;  // mean coherent speed in the best box, full-resolution px/frame x 256
    PointQ8 position;      // centre of the best box, full-resolution coordinates
};

class Locator {
public:
    // level: the pyramid level whose flow is searched; box in full-resolution pixels;
    // vectors with an uncertainty above reliable_limit_q8 count as no motion.
    void configure(int level, int box_w, int box_h, int32_t reliable_limit_q8);
    LocatorResult evaluate(const FlowField& field);
    int level() const { return level_; }

private:
    // Column sums of u and v over the box height, one row of the searched level.
    std::array<int64_t, level_capacity_w(1)> col_u_{};
    std::array<int64_t, level_capacity_w(1)> col_v_{};
    int level_ = 2;
    int box_w_ = 8;  // at `level_`
    int box_h_ = 8;
    int32_t reliable_limit_q8_ = 64;
};

}  // namespace easecam::algo
