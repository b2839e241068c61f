// Rest offset, gesture segments and timing curves (docs/algorithm.md, "Per take").
//
// How p(i) is formed from speeds. The flow gives a velocity *at* frame t (the 5-frame stencil is
// centred on t); the operator's p(i) is the fraction of the move made *between* frames ts+i-1
// and ts+i. So each interval's displacement is the integral of V over it, estimated with the
// four-point rule (-V(t-2) + 13 V(t-1) + 13 V(t) - V(t+1)) / 24, exact for a cubic speed profile,
// falling back to the trapezoid (V(t-1) + V(t)) / 2 where a neighbour is undefined; p is the
// displacement divided by the total. Frames without a speed (the first and last two of a take)
// count as V = 0.
//
// The two end intervals are the exception. The stencil at ts (and at te) straddles the boundary
// between rest and motion, so where a move starts or stops at speed V(ts) (V(te)) reads about
// half the speed, and an interpolation through it loses a third of the first (last) interval,
// the largest one of an ease-out (ease-in). Inside the segment the speed profile is smooth, so
// the end intervals are extrapolated linearly from the two nearest inner frames instead:
// (3 V(ts+1) - V(ts+2)) / 2. That is exact for a linear profile, so it serves a move that leaves
// rest at speed and one that eases out of it alike.
#include "easecam/algo/timing.h"

#include <array>

#include "easecam/algo/capacity.h"
#include "easecam/algo/fixed_point.h"

namespace easecam::algo {

namespace {

// In-place Shell sort (insertion sorts over shrinking gaps) for the selections below (five
// speeds around a frame, or up to kMaxTakeFrames once per take; never per camera frame): the
// gaps keep it fast enough for a 7200-frame take without a heap or recursion.
void sort_i32(int32_t* a, int n) {
    static constexpr int kGaps[] = {1750, 701, 301, 132, 57, 23, 10, 4, 1};
    for (int gap : kGaps) {
        for (int i = gap; i < n; ++i) {
            const int32_t v = a[i];
            int j = i;
            while (j >= gap && a[j - gap] > v) {
                a[j] = a[j - gap];
                j -= gap;
            }
            a[j] = v;
        }
    }
}

// A burst above this many times the median of the five frames around it (and by at least
// kBurstMinQ8) is a light event, not the hand: the stencil spreads each interval's motion over
// four frames (weights 28, 100, 100, 28), so a moving hand's speed cannot rise and fall within
// one or two frames. Such bursts are a shadow edge or a spotlight crossing the window; the frame
// counts as the median instead. (A flick of 4 frames or less would be clipped too.)
constexpr int32_t kBurstRatioQ8 = 384;  // 1.5
constexpr int32_t kBurstMinQ8 = 128;    // 0.5 px/frame

// v(t) as the timing maths use it: the measured speed, with bursts replaced (see above).
int32_t measured_q8(const SpeedSeries& s, int t) {
    const int32_t v = s.speed_q8[static_cast<std::size_t>(t)];
    std::array<int32_t, 5> w{};
    int n = 0;
    for (int k = t - 2; k <= t + 2; ++k)
        if (s.defined(k)) w[static_cast<std::size_t>(n++)] = s.speed_q8[static_cast<std::size_t>(k)];
    if (n < 5) return v;
    sort_i32(w.data(), n);
    const int64_t median = w[2];
    const bool burst = int64_t{v} * kOneQ8 > median * kBurstRatioQ8 && v - median > kBurstMinQ8;
    return burst ? static_cast<int32_t>(median) : v;
}

int32_t offset_free(const SpeedSeries& s, int t, int32_t offset_q8) {
    if (!s.defined(t)) return 0;
    const int32_t v = measured_q8(s, t) - offset_q8;
    return v > 0 ? v : 0;
}

struct RestStats {
    int32_t level_q8 = 0;   // median speed at rest
    int32_t spread_q8 = 0;  // robust spread (1.5 x median absolute deviation)
    int count = 0;
};

// Median and spread of the defined speeds for which `keep(t)` holds.
template <class Keep>
RestStats rest_stats(const SpeedSeries& s, Keep keep) {
    std::array<int32_t, kMaxTakeFrames> buf;
    int n = 0;
    for (int t = 0; t < s.size() && n < kMaxTakeFrames; ++t)
        if (s.defined(t) && keep(t)) buf[static_cast<std::size_t>(n++)] = measured_q8(s, t);
    RestStats r;
    r.count = n;
    if (n == 0) return r;
    sort_i32(buf.data(), n);
    r.level_q8 = buf[static_cast<std::size_t>(n / 2)];
    for (int i = 0; i < n; ++i) {
        const int32_t d = buf[static_cast<std::size_t>(i)] - r.level_q8;
        buf[static_cast<std::size_t>(i)] = d < 0 ? -d : d;
    }
    sort_i32(buf.data(), n);
    r.spread_q8 = buf[static_cast<std::size_t>(n / 2)] * 3 / 2;
    return r;
}

// Fewest frames the main gesture's surroundings must leave for a rest estimate of their own.
constexpr int kMinRestFrames = 10;

// The slowest fifth of the take (a take is mostly rest and eases).
RestStats slowest_fifth_rest(const SpeedSeries& s) {
    std::array<int32_t, kMaxTakeFrames> buf;
    int n = 0;
    for (int t = 0; t < s.size() && n < kMaxTakeFrames; ++t)
        if (s.defined(t)) buf[static_cast<std::size_t>(n++)] = measured_q8(s, t);
    if (n == 0) return {};
    sort_i32(buf.data(), n);
    const int32_t cut = buf[static_cast<std::size_t>(n / 5)];
    return rest_stats(s, [&](int t) { return measured_q8(s, t) <= cut; });
}

// The rest around the main gesture: the frames away from its body, the run of frames with the
// largest sum of v - peak/4 (faster frames add to it, slower ones take away, so a tremor burst
// in the rest joins it only where it touches it), widened by a quarter of its length on either
// side (the eases are slow but not rest). Count 0 when that leaves fewer than kMinRestFrames.
// Where the hand trembles at rest, the slowest fifth of the take holds only its stillest
// moments, so the rest level and spread it gives are too low: tremor rises above the gesture
// threshold and the gesture swallows the rest.
RestStats rest_around_main_body(const SpeedSeries& s) {
    int32_t peak = 0;
    for (int t = 0; t < s.size(); ++t) {
        const int32_t v = offset_free(s, t, 0);
        if (v > peak) peak = v;
    }
    const int64_t quarter = peak / 4;
    int64_t best = 0, run = 0;
    int body_a = -1, body_b = -1, run_a = 0;
    for (int t = 0; t < s.size(); ++t) {  // maximum-sum run (Kadane)
        if (run <= 0) {
            run = 0;
            run_a = t;
        }
        run += offset_free(s, t, 0) - quarter;
        if (run > best) {
            best = run;
            body_a = run_a;
            body_b = t;
        }
    }
    if (body_a < 0) return {};
    const int guard = (body_b - body_a + 1) / 4;
    const RestStats r = rest_stats(s, [&](int t) { return t < body_a - guard || t > body_b + guard; });
    return r.count >= kMinRestFrames ? r : RestStats{};
}

// A first rest estimate: the rest around the main gesture, or else the slowest fifth.
RestStats initial_rest(const SpeedSeries& s) {
    const RestStats r = rest_around_main_body(s);
    return r.count > 0 ? r : slowest_fifth_rest(s);
}

// Shortest segment whose end intervals are extrapolated from inside (two inner frames per end,
// distinct from the other end's).
constexpr int kMinFramesForEndExtrapolation = 4;

// Minimum peak of a gesture: below this there is no gesture to speak of.
constexpr int32_t kMinPeakQ8 = 51;  // 0.2 px/frame

// Puts a gesture end that eases out of (into) rest on its frame. The thresholds above place such
// an end a frame early or late: the frame at ts reads a third of the next one's speed (the
// stencil sees the motion after it), and hand tremor raises the rest level. Where the speed
// ramps up from rest, the line through V(c+2) and V(c+3) reaches zero at the start (exact for a
// linear ramp, and frames c+2 on are clear of the stencil's smear). So among ts, ts-1 and ts+1,
// the start is the first candidate c whose line reaches zero within half a frame of c:
// 1.5 < V(c+2) / (V(c+3) - V(c+2)) <= 2.5. A move that starts at speed has no rising line there
// and keeps its end. `dir` is +1 for the start, -1 for the end (mirrored); `limit` is a frame the
// start may not precede (the previous gesture's end) or the end may not reach (its own start).
int32_t refine_ramp_end(const SpeedSeries& s, int32_t offset_q8, Segment g, int32_t limit, int dir) {
    const int32_t at = dir > 0 ? g.ts : g.te;
    for (int32_t c : {at, at - dir, at + dir}) {
        const int f1 = c + 2 * dir, f2 = c + 3 * dir;
        const bool inside = dir > 0 ? (c >= limit && f2 <= g.te) : (c > limit && f2 >= limit);
        if (!inside) continue;
        if (!s.defined(c) || !s.defined(f1) || !s.defined(f2)) continue;
        const int64_t v1 = offset_free(s, f1, offset_q8);
        const int64_t rise = offset_free(s, f2, offset_q8) - v1;
        if (rise > 0 && 3 * rise < 2 * v1 && 2 * v1 <= 5 * rise) return c;
    }
    return at;
}

// The kernel fit, the last word on each gesture end. Where the hand leaves (reaches) rest, V is
// the stencil's weights (28, 100, 100, 28 /256 over the four intervals around a frame) applied to
// the interval displacements d_j, which are zero on the rest side. Model the last kEndFitIntervals
// intervals before a candidate end e as a ramp with non-negative ends, fit it to V by least
// squares over a window that is the same for every candidate, and move the end to e0 - 1 or
// e0 + 1 only where that fits decisively better (by 1/kEndFitMargin of the window's sum of
// squares): on a smooth ease into rest every candidate fits alike and the threshold end stays.
constexpr int kEndFitIntervals = 4;
constexpr int kEndFitMargin = 200;
constexpr int32_t kStencilWeights[4] = {28, 100, 100, 28};

// Residual sum of squares of the best ramp d_j = (u (j - jlo) + z (e - 1 - j)) / L, u, z >= 0,
// for the end candidate `e`, against y over frames [t0, t0 + count). `v(t)` is the offset-free
// speed in the end's orientation (the start is fitted in mirrored time).
template <class Speed>
i128 ramp_fit_residual(Speed v, int e, int jlo, int t0, int count) {
    int64_t pp = 0, pq = 0, qq = 0, py = 0, qy = 0, yy = 0;
    for (int t = t0; t < t0 + count; ++t) {
        int64_t p = 0, q = 0;
        for (int i = 0; i < 4; ++i) {
            const int j = t - 2 + i;
            if (j < jlo || j >= e) continue;
            p += kStencilWeights[i] * (j - jlo);
            q += kStencilWeights[i] * (e - 1 - j);
        }
        const int64_t y = v(t);
        pp += p * p;
        pq += p * q;
        qq += q * q;
        py += p * y;
        qy += q * y;
        yy += y * y;
    }
    i128 explained = 0;  // the largest yy - residual over the feasible fits
    const i128 det = static_cast<i128>(pp) * qq - static_cast<i128>(pq) * pq;
    if (det > 0) {
        const i128 u = static_cast<i128>(qq) * py - static_cast<i128>(pq) * qy;
        const i128 z = static_cast<i128>(pp) * qy - static_cast<i128>(pq) * py;
        if (u >= 0 && z >= 0) explained = (u * py + z * qy) / det;
    }
    if (pp > 0 && py > 0 && static_cast<i128>(py) * py / pp > explained) explained = static_cast<i128>(py) * py / pp;
    if (qq > 0 && qy > 0 && static_cast<i128>(qy) * qy / qq > explained) explained = static_cast<i128>(qy) * qy / qq;
    return static_cast<i128>(yy) - explained;
}

// The end among e0 - 1, e0, e0 + 1 (in the end's orientation: later is further from the
// gesture) that the ramp fits decisively best; `lo` and `hi` bound the candidates. A candidate
// e is possible only where frame e + 2 reads rest (at most `rest_q8`): the stencil there sees
// no interval of the move. (Fast accelerations read steeper than the kernel says, and the fit
// alone moved such starts a frame late past a frame that plainly moved.)
template <class Speed>
int fit_gesture_end(Speed v, int e0, int lo, int hi, int32_t rest_q8) {
    const int jlo = e0 - 1 - kEndFitIntervals;
    const int t0 = jlo + 2, count = (e0 + 4) - t0 + 1;
    int64_t yy = 0;
    for (int t = t0; t < t0 + count; ++t) yy += int64_t{v(t)} * v(t);
    const i128 at_e0 = ramp_fit_residual(v, e0, jlo, t0, count);
    int best = e0;
    i128 best_residual = at_e0;
    for (int e : {e0 - 1, e0 + 1}) {
        if (e < lo || e > hi || v(e + 2) > rest_q8) continue;
        const i128 r = ramp_fit_residual(v, e, jlo, t0, count);
        if (r < best_residual) {
            best = e;
            best_residual = r;
        }
    }
    return at_e0 <= best_residual + yy / kEndFitMargin ? e0 : best;
}

// Frames at rest that part two tries: the stencil spreads motion over four frames, so an
// overshoot's turn, which stops only for an instant, leaves fewer between its two runs.
constexpr int kRestBetweenTries = 4;

// Whether `b` moves the window back the way `a` moved it: the marker displacements of the two
// point more than about 135 degrees apart (cosine below -0.7; the window wanders across the
// hand, so the two stages of one move can read up to 110 degrees apart). False without a marker.
bool moves_back(const SpeedSeries& s, Segment a, Segment b) {
    if (static_cast<int>(s.marker.size()) < s.size() || b.te >= static_cast<int>(s.marker.size())) return false;
    const auto at = [&](int t) { return s.marker[static_cast<std::size_t>(t)]; };
    const int64_t ax = at(a.te).x_q8 - at(a.ts).x_q8, ay = at(a.te).y_q8 - at(a.ts).y_q8;
    const int64_t bx = at(b.te).x_q8 - at(b.ts).x_q8, by = at(b.te).y_q8 - at(b.ts).y_q8;
    const i128 dot = static_cast<i128>(ax) * bx + static_cast<i128>(ay) * by;
    const i128 norms = static_cast<i128>(ax * ax + ay * ay) * (bx * bx + by * by);
    return dot < 0 && 100 * dot * dot > 49 * norms;
}

int find_gestures_with(const SpeedSeries& s, int32_t offset_q8, int32_t spread_q8, std::span<Segment> out) {
    const int n = s.size();
    int32_t peak = 0;
    for (int t = 0; t < n; ++t) {
        const int32_t v = offset_free(s, t, offset_q8);
        if (v > peak) peak = v;
    }
    if (peak < kMinPeakQ8) return 0;
    // A core is where V clearly exceeds rest; it is then widened to where V falls back to rest.
    int32_t hi = peak / 8;
    if (hi < 3 * spread_q8) hi = 3 * spread_q8;
    if (hi >= peak) hi = peak / 2;
    int32_t lo = peak / 32;
    if (lo < spread_q8) lo = spread_q8;
    if (lo >= hi) lo = hi / 2;
    std::array<Segment, kMaxGestures> found{};
    int count = 0;
    int t = 0;
    while (t < n && count < kMaxGestures) {
        if (offset_free(s, t, offset_q8) <= hi) {
            ++t;
            continue;
        }
        int a = t, b = t;
        while (b + 1 < n && offset_free(s, b + 1, offset_q8) > hi) ++b;
        // Widen to the last frame at rest on either side. The 5-frame stencil spreads each
        // interval's motion over the frames around it with weights 28, 100, 100, 28 (/256, the
        // filter taps in flow.cpp), so the frame before a move starts (after it ends) shows an
        // echo: at most 28/128 of the V of the frame where the hand leaves (reaches) rest when the
        // move starts at speed. Such a frame belongs to the rest, not the move.
        auto echo = [&](int rest, int moving) {
            // Only next to a frame clearly in motion (above the core threshold): in the slow
            // start of a gentle ease, a frame a quarter of the next is the move, not an echo.
            const int32_t vm = offset_free(s, moving, offset_q8);
            return vm > 2 * lo && offset_free(s, rest, offset_q8) * 4 <= vm;
        };
        // A knee: below the core threshold, the next frame out clearly faster (by more than the
        // rest spread) than the one inside it. A move's ease falls into rest without rising
        // again, so what rises there is other motion next to the move (a shadow's edge crossing
        // the window before the hand leaves): it belongs to the rest, not to the move.
        auto knee = [&](int outer, int inner) {
            const int32_t vi = offset_free(s, inner, offset_q8);
            return vi <= hi && offset_free(s, outer, offset_q8) > vi + spread_q8;
        };
        while (a > 0 && offset_free(s, a, offset_q8) > lo && !echo(a - 1, a) && !knee(a - 1, a)) --a;
        while (b < n - 1 && offset_free(s, b, offset_q8) > lo && !echo(b + 1, b) && !knee(b + 1, b)) ++b;
        Segment g{a, b};
        if (count > 0 && g.ts <= found[static_cast<std::size_t>(count - 1)].te) {
            found[static_cast<std::size_t>(count - 1)].te = g.te;  // overlapping: one gesture
        } else if (g.te > g.ts) {
            found[static_cast<std::size_t>(count++)] = g;
        }
        t = b + 1;
    }
    // Merge gestures separated by a short pause (a two-stage move is one gesture), unless the
    // hand came back after a rest: that is a second try (or the way back before one).
    int m = 0;
    for (int i = 0; i < count; ++i) {
        if (m > 0) {
            Segment& prev = found[static_cast<std::size_t>(m - 1)];
            const Segment& cur = found[static_cast<std::size_t>(i)];
            const int gap = cur.ts - prev.te;
            const int shorter = prev.frames() < cur.frames() ? prev.frames() : cur.frames();
            const bool came_back = gap >= kRestBetweenTries && moves_back(s, prev, cur);
            if (gap * 3 <= prev.frames() + cur.frames() && gap <= shorter && !came_back) {
                prev.te = cur.te;
                continue;
            }
        }
        found[static_cast<std::size_t>(m++)] = found[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < m; ++i) {
        Segment& g = found[static_cast<std::size_t>(i)];
        const int32_t floor_ts = i > 0 ? found[static_cast<std::size_t>(i - 1)].te : 0;
        g.ts = refine_ramp_end(s, offset_q8, g, floor_ts, +1);
        g.te = refine_ramp_end(s, offset_q8, g, g.ts, -1);
        const int32_t ceil_te = i + 1 < m ? found[static_cast<std::size_t>(i + 1)].ts : n - 1;
        // The start in mirrored time (frame -t), so one fit serves both ends.
        const auto mirrored = [&](int f) { return offset_free(s, -f, offset_q8); };
        const auto forward = [&](int f) { return offset_free(s, f, offset_q8); };
        g.ts = -fit_gesture_end(mirrored, -g.ts, -(g.te - kMinFramesForEndExtrapolation), -floor_ts, 3 * spread_q8);
        g.te = fit_gesture_end(forward, g.te, g.ts + kMinFramesForEndExtrapolation, ceil_te, 3 * spread_q8);
    }
    const int written = m < static_cast<int>(out.size()) ? m : static_cast<int>(out.size());
    for (int i = 0; i < written; ++i) out[static_cast<std::size_t>(i)] = found[static_cast<std::size_t>(i)];
    return written;
}

int64_t distance_q8(const SpeedSeries& s, int32_t offset_q8, Segment g) {
    int64_t d = 0;
    for (int t = g.ts + 1; t <= g.te; ++t) d += offset_free(s, t, offset_q8);
    return d;
}

}  // namespace

Status estimate_rest_offset(const SpeedSeries& s, int32_t& offset_q8) {
    RestStats r = initial_rest(s);
    if (r.count < 3) return {StatusCode::kNotReady, "too few speed samples to estimate the rest offset"};
    // Refine: the rest is everything outside the gestures found with the first estimate, with a
    // two-frame guard band.
    std::array<Segment, kMaxGestures> g{};
    const int ng = find_gestures_with(s, r.level_q8, r.spread_q8, g);
    const RestStats refined = rest_stats(s, [&](int t) {
        for (int i = 0; i < ng; ++i)
            if (t >= g[static_cast<std::size_t>(i)].ts - 2 && t <= g[static_cast<std::size_t>(i)].te + 2) return false;
        return true;
    });
    offset_q8 = refined.count >= 5 ? refined.level_q8 : r.level_q8;
    return Status::success();
}

int find_gestures(const SpeedSeries& s, int32_t offset_q8, std::span<Segment> out) {
    // The rest spread: that of the rest around the main gesture; without one, that of the frames
    // near the given offset (a tremor's bursts above them are then missed).
    RestStats r = rest_around_main_body(s);
    if (r.count == 0)
        r = rest_stats(s, [&](int t) { return measured_q8(s, t) <= offset_q8 + offset_q8 / 2 + 26; });
    return find_gestures_with(s, offset_q8, r.spread_q8, out);
}

Status find_main_gesture(const SpeedSeries& s, int32_t offset_q8, Segment& segment) {
    std::array<Segment, kMaxGestures> g{};
    const int n = find_gestures(s, offset_q8, g);
    if (n == 0) return {StatusCode::kNotFound, "no gesture found: the speed never rises clearly above rest"};
    int best = 0;
    int64_t best_d = -1;
    for (int i = 0; i < n; ++i) {
        const int64_t d = distance_q8(s, offset_q8, g[static_cast<std::size_t>(i)]);
        if (d > best_d) {
            best_d = d;
            best = i;
        }
    }
    segment = g[static_cast<std::size_t>(best)];
    return Status::success();
}

Status timing_curve(const SpeedSeries& s, int32_t offset_q8, Segment seg, std::span<int32_t> p_q30) {
    if (seg.ts < 0 || seg.te >= s.size() || seg.te <= seg.ts)
        return {StatusCode::kInvalidArgument, "segment must satisfy 0 <= ts < te < frames"};
    const int f = seg.frames();
    if (static_cast<int>(p_q30.size()) < f) return {StatusCode::kCapacityExceeded, "timing buffer too small"};
    // Interval displacements x 24 (Q8 px), into p_q30 as scratch first.
    int64_t total = 0;
    std::array<int64_t, kMaxTakeFrames> d{};
    for (int i = 1; i <= f; ++i) {
        const int t = seg.ts + i;
        const int64_t a = offset_free(s, t - 1, offset_q8), b = offset_free(s, t, offset_q8);
        // The inner frames next to an end interval, nearest first (first: ts+1, ts+2; last:
        // te-1, te-2), when the segment is long enough to have two on each side.
        const int near = i == 1 ? seg.ts + 1 : seg.te - 1;
        const int far = i == 1 ? seg.ts + 2 : seg.te - 2;
        int64_t di;
        if ((i == 1 || i == f) && f >= kMinFramesForEndExtrapolation && s.defined(near) && s.defined(far))
            di = 12 * (3 * offset_free(s, near, offset_q8) - offset_free(s, far, offset_q8));
        else if (s.defined(t - 2) && s.defined(t + 1) && s.defined(t - 1) && s.defined(t))
            di = -offset_free(s, t - 2, offset_q8) + 13 * a + 13 * b - offset_free(s, t + 1, offset_q8);
        else
            di = 12 * (a + b);
        if (di < 0) di = 0;
        d[static_cast<std::size_t>(i - 1)] = di;
        total += di;
    }
    if (total <= 0) return {StatusCode::kNotFound, "no motion inside the segment"};
    // Cumulative rounding: p(i) = round(C_i 2^30 / C) - round(C_{i-1} 2^30 / C) is never
    // negative and the curve sums to exactly 2^30.
    int64_t cum = 0;
    int64_t prev = 0;
    for (int i = 0; i < f; ++i) {
        cum += d[static_cast<std::size_t>(i)];
        const int64_t r = static_cast<int64_t>(round_div(static_cast<i128>(cum) << kQ30, total));
        p_q30[static_cast<std::size_t>(i)] = static_cast<int32_t>(r - prev);
        prev = r;
    }
    return Status::success();
}

}  // namespace easecam::algo
