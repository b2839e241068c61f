#include "easecam/algo/locator.h"

#include "easecam/algo/fixed_point.h"

namespace easecam::algo {

void Locator::configure(int level, int box_w, int box_h, int32_t reliable_limit_q8) {
    level_ = level < 1 ? 1 : level;
    reliable_limit_q8_ = reliable_limit_q8;
    box_w_ = (box_w >> level_) < 2 ? 2 : (box_w >> level_);
    box_h_ = (box_h >> level_) < 2 ? 2 : (box_h >> level_);
}

LocatorResult Locator::evaluate(const FlowField& field) {
    const int w = field.width(), h = field.height();
    const int32_t limit = reliable_limit_q8_;
    // A reliable vector, or no motion.
    auto reliable = [&](int x, int y) { return field.uncertainty_q8.at(x, y) <= limit; };
    auto u_at = [&](int x, int y) { return reliable(x, y) ? field.u_q8.at(x, y) : 0; };
    auto v_at = [&](int x, int y) { return reliable(x, y) ? field.v_q8.at(x, y) : 0; };
    const int bw = box_w_ < w ? box_w_ : w;
    const int bh = box_h_ < h ? box_h_ : h;
    LocatorResult best;
    int64_t best_len2 = -1;
    // Sliding box over every position where it fits; column sums make each step O(1).
    for (int x = 0; x < w; ++x) {
        int64_t su = 0, sv = 0;
        for (int y = 0; y < bh; ++y) {
            su += u_at(x, y);
            sv += v_at(x, y);
        }
        col_u_[static_cast<std::size_t>(x)] = su;
        col_v_[static_cast<std::size_t>(x)] = sv;
    }
    for (int y0 = 0; y0 + bh <= h; ++y0) {
        if (y0 > 0) {
            for (int x = 0; x < w; ++x) {
                col_u_[static_cast<std::size_t>(x)] += u_at(x, y0 + bh - 1) - u_at(x, y0 - 1);
                col_v_[static_cast<std::size_t>(x)] += v_at(x, y0 + bh - 1) - v_at(x, y0 - 1);
            }
        }
        int64_t su = 0, sv = 0;
        for (int x = 0; x < bw; ++x) {
            su += col_u_[static_cast<std::size_t>(x)];
            sv += col_v_[static_cast<std::size_t>(x)];
        }
        for (int x0 = 0; x0 + bw <= w; ++x0) {
            if (x0 > 0) {
                su += col_u_[static_cast<std::size_t>(x0 + bw - 1)] - col_u_[static_cast<std::size_t>(x0 - 1)];
                sv += col_v_[static_cast<std::size_t>(x0 + bw - 1)] - col_v_[static_cast<std::size_t>(x0 - 1)];
            }
            // Compare squared lengths with 2^-16 scaling so the product stays in 64 bits.
            const int64_t a = su >> 4, b = sv >> 4;
            const int64_t len2 = a * a + b * b;
            if (len2 > best_len2) {
                best_len2 = len2;
                best.position.x_q8 = ((x0 << level_) + ((bw << level_) >> 1)) << kQ8;
                best.position.y_q8 = ((y0 << level_) + ((bh << level_) >> 1)) << kQ8;
                const int64_t area = static_cast<int64_t>(bw) * bh;
                // Mean vector length over the box, scaled to full resolution.
                best.score_q8 = static_cast<int32_t>(
                    (static_cast<int64_t>(isqrt_u64(static_cast<uint64_t>(su * su + sv * sv))) << level_) / area);
            }
        }
    }
    return best;
}

}  // namespace easecam::algo
