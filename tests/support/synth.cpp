#include "support/synth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace easecam::synth {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSub = 4;                 // sub-cells per pixel and axis where the hand is
constexpr double kEdgePx = 0.8;         // width of the hand's antialiased edge
constexpr double kBackgroundMean = 100;
constexpr double kBackgroundStd = 22;
constexpr double kSkinLevel = 170;
constexpr double kSkinTextureStd = 4;
constexpr int kJitterTaperFrames = 6;

// --- deterministic random numbers (same on every platform, unlike <random>'s distributions) ---

uint64_t splitmix64(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// Independent streams per purpose and frame, so the sequence does not depend on render order.
enum class Stream : uint64_t { kBackground = 1, kSkin, kIllumination, kFlicker, kNoise, kJitter,
                               kTranslation };

class Rng {
public:
    Rng(uint32_t seed, Stream stream, uint64_t index = 0) {
        state_ = (uint64_t(seed) << 32) ^ (uint64_t(stream) << 56) ^ index;
        splitmix64(state_);
    }
    double uniform() { return double(splitmix64(state_) >> 11) * 0x1.0p-53; }  // [0, 1)
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        const double u1 = 1.0 - uniform();  // (0, 1]
        const double u2 = uniform();
        const double r = std::sqrt(-2.0 * std::log(u1));
        spare_ = r * std::sin(2 * kPi * u2);
        has_spare_ = true;
        return r * std::cos(2 * kPi * u2);
    }

private:
    uint64_t state_;
    double spare_ = 0;
    bool has_spare_ = false;
};

double smoothstep01(double s) {
    s = std::clamp(s, 0.0, 1.0);
    return s * s * (3 - 2 * s);
}
double smoothstep01_velocity(double s) { return (s < 0 || s > 1) ? 0.0 : 6 * s * (1 - s); }
double smoothstep(double e0, double e1, double x) { return smoothstep01((x - e0) / (e1 - e0)); }

double sinc(double a) { return std::abs(a) < 1e-9 ? 1.0 : std::sin(a) / a; }

// --- band-limited textures: sums of sinusoids --------------------------------------------------

struct Wave {
    double kx, ky, phase, amp;
};

std::vector<Wave> make_waves(Rng& rng, int count, double lambda_min, double lambda_max,
                             double std_target) {
    std::vector<Wave> waves;
    double power = 0;
    for (int i = 0; i < count; ++i) {
        const double lambda = lambda_min * std::pow(lambda_max / lambda_min, rng.uniform());
        const double theta = rng.uniform(0, 2 * kPi);
        const double k = 2 * kPi / lambda;
        // More energy at long wavelengths, as in natural images.
        const double amp = std::sqrt(lambda) * rng.uniform(0.5, 1.0);
        waves.push_back({k * std::cos(theta), k * std::sin(theta), rng.uniform(0, 2 * kPi), amp});
        power += amp * amp / 2;
    }
    const double scale = std_target / std::sqrt(power);
    for (Wave& w : waves) w.amp *= scale;
    return waves;
}

// Box averages of `mean + sum of waves` over the nx x ny cells of size `step` whose first cell
// starts at (x0, y0): exact (the box filter of a sinusoid is the same sinusoid times a sinc).
// Separable per wave: cos(a + b) = cos a cos b - sin a sin b.
std::vector<double> render_waves(const std::vector<Wave>& waves, double mean, int nx, int ny,
                                 double x0, double y0, double step) {
    std::vector<double> out(std::size_t(nx) * ny, mean);
    std::vector<double> cx(nx), sx(nx), cy(ny), sy(ny);
    for (const Wave& w : waves) {
        const double a = w.amp * sinc(w.kx * step / 2) * sinc(w.ky * step / 2);
        for (int i = 0; i < nx; ++i) {
            const double arg = w.kx * (x0 + (i + 0.5) * step);
            cx[i] = std::cos(arg);
            sx[i] = std::sin(arg);
        }
        for (int j = 0; j < ny; ++j) {
            const double arg = w.ky * (y0 + (j + 0.5) * step) + w.phase;
            cy[j] = a * std::cos(arg);
            sy[j] = a * std::sin(arg);
        }
        for (int j = 0; j < ny; ++j) {
            double* row = &out[std::size_t(j) * nx];
            for (int i = 0; i < nx; ++i) row[i] += cx[i] * cy[j] - sx[i] * sy[j];
        }
    }
    return out;
}

double wave_value(const std::vector<Wave>& waves, double x, double y) {
    double v = 0;
    for (const Wave& w : waves) v += w.amp * std::cos(w.kx * x + w.ky * y + w.phase);
    return v;
}

std::vector<Wave> background_waves(uint32_t seed, Stream stream, int height) {
    Rng rng(seed, stream);
    const double frame_scale = std::max(1.0, height / 120.0);
    return make_waves(rng, 32, 4.0, 40.0 * frame_scale, kBackgroundStd);
}

// --- the hand ---------------------------------------------------------------------------------

struct Capsule {
    double ax, ay, bx, by, r;
};

double capsule_distance(const Capsule& c, double x, double y) {
    const double px = x - c.ax, py = y - c.ay, vx = c.bx - c.ax, vy = c.by - c.ay;
    const double h = std::clamp((px * vx + py * vy) / (vx * vx + vy * vy), 0.0, 1.0);
    return std::hypot(px - h * vx, py - h * vy) - c.r;
}

// Signed distance to an axis-aligned ellipse (first-order approximation, exact on the boundary
// and accurate near it, which is all the antialiasing and shading need).
double ellipse_distance(double x, double y, double rx, double ry) {
    const double qx = x / rx, qy = y / ry;
    const double q = std::hypot(qx, qy);
    const double g = std::hypot(qx / rx, qy / ry);
    if (g < 1e-12) return -std::min(rx, ry);
    return (q - 1) * q / g;
}

// Premultiplied coverage and luminance of the hand on a grid of nodes spaced 1/kSub px,
// relative to the palm centre. Rendering bilinearly interpolates it at each sub-cell centre.
class HandRaster {
public:
    HandRaster(double scale, bool forearm, int frame_height, uint32_t seed) {
        const double k = scale;
        palm_rx_ = 11 * k;
        palm_ry_ = 12.5 * k;
        parts_ = {{-7.5 * k, -7 * k, -9 * k, -24 * k, 2.5 * k},    // index
                  {-2.5 * k, -8 * k, -2.8 * k, -27 * k, 2.6 * k},  // middle
                  {2.5 * k, -8 * k, 3.3 * k, -25.5 * k, 2.5 * k},  // ring
                  {7.5 * k, -6 * k, 10 * k, -20 * k, 2.2 * k},     // little
                  {-9 * k, 2 * k, -19 * k, -9 * k, 3.0 * k}};      // thumb
        double bottom = 13 * k;
        if (forearm) {
            // Long enough to leave the frame at the bottom wherever the palm is.
            const double end = frame_height + 10 * k;
            parts_.push_back({0, 6 * k, 0, end, 8.5 * k});
            bottom = end + 8.5 * k;
        }
        Rng rng(seed, Stream::kSkin);
        skin_ = make_waves(rng, 8, 3 * k, 10 * k, kSkinTextureStd);

        // Node (i, j) sits at offset (x0 + i / kSub, y0 + j / kSub). The half-cell offset puts
        // nodes on the sub-cell centres when the palm centre is on an integer position.
        x0_ = -std::ceil(23 * k + 2) + 0.5 / kSub;
        y0_ = -std::ceil(33 * k + 2) + 0.5 / kSub;
        nx_ = int(std::ceil((-x0_ + 23 * k + 2) * kSub)) + 1;
        ny_ = int(std::ceil((-y0_ + bottom + 2) * kSub)) + 1;
        alpha_.assign(std::size_t(nx_) * ny_, 0.0f);
        lum_.assign(alpha_.size(), 0.0f);
        const double shade_depth = 3 * k;
        for (int j = 0; j < ny_; ++j) {
            for (int i = 0; i < nx_; ++i) {
                const double x = x0_ + double(i) / kSub, y = y0_ + double(j) / kSub;
                const double d = distance(x, y);
                const double a = std::clamp(0.5 - d / kEdgePx, 0.0, 1.0);
                if (a <= 0) continue;
                // Darker rims: soft shading of round fingers and palm.
                const double shade = 0.8 + 0.2 * smoothstep(0, shade_depth, -d);
                const double lum = kSkinLevel * shade + wave_value(skin_, x, y);
                alpha_[std::size_t(j) * nx_ + i] = float(a);
                lum_[std::size_t(j) * nx_ + i] = float(a * lum);
            }
        }
    }

    // Bilinear fetch at offset (ox, oy) from the palm centre: coverage and premultiplied value.
    void fetch(double ox, double oy, double& alpha, double& lum) const {
        const double fi = (ox - x0_) * kSub, fj = (oy - y0_) * kSub;
        const double fi0 = std::floor(fi), fj0 = std::floor(fj);
        const int i = int(fi0), j = int(fj0);
        if (i < 0 || j < 0 || i + 1 >= nx_ || j + 1 >= ny_) {
            alpha = lum = 0;
            return;
        }
        const double wx = fi - fi0, wy = fj - fj0;
        const std::size_t p = std::size_t(j) * nx_ + i;
        const double w00 = (1 - wx) * (1 - wy), w10 = wx * (1 - wy), w01 = (1 - wx) * wy,
                     w11 = wx * wy;
        alpha = w00 * alpha_[p] + w10 * alpha_[p + 1] + w01 * alpha_[p + nx_] +
                w11 * alpha_[p + nx_ + 1];
        lum = w00 * lum_[p] + w10 * lum_[p + 1] + w01 * lum_[p + nx_] + w11 * lum_[p + nx_ + 1];
    }

    double x_min() const { return x0_; }
    double y_min() const { return y0_; }
    double x_max() const { return x0_ + double(nx_ - 1) / kSub; }
    double y_max() const { return y0_ + double(ny_ - 1) / kSub; }

private:
    double distance(double x, double y) const {
        double d = ellipse_distance(x, y, palm_rx_, palm_ry_);
        for (const Capsule& c : parts_) d = std::min(d, capsule_distance(c, x, y));
        return d;
    }

    double palm_rx_ = 0, palm_ry_ = 0;
    std::vector<Capsule> parts_;
    std::vector<Wave> skin_;
    double x0_ = 0, y0_ = 0;
    int nx_ = 0, ny_ = 0;
    std::vector<float> alpha_, lum_;
};

// --- trajectory --------------------------------------------------------------------------------

struct Tremor {
    std::vector<double> freq_cpf, amp_x, amp_y, phase_x, phase_y;
};

Tremor make_tremor(const GestureSpec& spec) {
    Tremor t;
    if (spec.rest_jitter <= 0) return t;
    Rng rng(spec.seed, Stream::kJitter);
    double px = 0, py = 0;
    for (int i = 0; i < 4; ++i) {
        // Physiological tremor, 3-9 Hz, kept below 0.4 cycles/frame.
        t.freq_cpf.push_back(std::min(rng.uniform(3, 9) / spec.fps, 0.4));
        t.amp_x.push_back(rng.uniform(0.3, 1.0));
        t.amp_y.push_back(rng.uniform(0.3, 1.0));
        t.phase_x.push_back(rng.uniform(0, 2 * kPi));
        t.phase_y.push_back(rng.uniform(0, 2 * kPi));
        px += t.amp_x.back() * t.amp_x.back() / 2;
        py += t.amp_y.back() * t.amp_y.back() / 2;
    }
    for (double& a : t.amp_x) a *= spec.rest_jitter / std::sqrt(px);
    for (double& a : t.amp_y) a *= spec.rest_jitter / std::sqrt(py);
    return t;
}

class Trajectory {
public:
    explicit Trajectory(const GestureSpec& spec)
        : spec_(spec), tremor_(make_tremor(spec)) {
        const double k = spec.hand_scale * spec.height / 120.0;
        start_x_ = spec.start_x ? *spec.start_x : (spec.width - 1) / 2.0 - spec.dx / 2;
        // The fingers reach further up than the palm down: sit the palm a little low.
        start_y_ = spec.start_y ? *spec.start_y : (spec.height - 1) / 2.0 - spec.dy / 2 + 8 * k;
        ts_ = spec.rest_before;
        te_ = spec.rest_before + spec.move_frames;
        if (spec.retry_after > 0) {
            ts2_ = te_ + spec.retry_after;
            te2_ = ts2_ + spec.move_frames;
        }
    }

    // Fraction of the travel made by time t: the move out, less the retry's way back.
    double progress(double t) const {
        const auto at = [&](int start) {
            return ease_position(spec_.ease, std::clamp((t - start) / spec_.move_frames, 0.0, 1.0));
        };
        return at(ts_) - (retry() ? at(ts2_) : 0.0);
    }

    void position(double t, double& x, double& y) const {
        const double p = progress(t);
        x = start_x_ + spec_.dx * p;
        y = start_y_ + spec_.dy * p;
        double w, dw;
        tremor_window(t, w, dw);
        if (w > 0) {
            for (std::size_t i = 0; i < tremor_.freq_cpf.size(); ++i) {
                const double a = 2 * kPi * tremor_.freq_cpf[i] * t;
                x += w * tremor_.amp_x[i] * std::sin(a + tremor_.phase_x[i]);
                y += w * tremor_.amp_y[i] * std::sin(a + tremor_.phase_y[i]);
            }
        }
    }

    // Exact |d pos / dt|; at the start and end of the move (kinks for some shapes) the mean of
    // the two one-sided derivatives.
    double speed(double t) const {
        const double f = spec_.move_frames;
        const auto velocity = [&](int a, int b) {
            if (t > a && t < b) return ease_velocity(spec_.ease, (t - a) / f);
            if (t == a) return 0.5 * ease_velocity(spec_.ease, 0.0);
            if (t == b) return 0.5 * ease_velocity(spec_.ease, 1.0);
            return 0.0;
        };
        const double ease_v = velocity(ts_, te_) - (retry() ? velocity(ts2_, te2_) : 0.0);
        double vx = spec_.dx * ease_v / f, vy = spec_.dy * ease_v / f;
        double w, dw;
        tremor_window(t, w, dw);
        if (w > 0 || dw != 0) {
            for (std::size_t i = 0; i < tremor_.freq_cpf.size(); ++i) {
                const double om = 2 * kPi * tremor_.freq_cpf[i];
                const double ax = om * t + tremor_.phase_x[i], ay = om * t + tremor_.phase_y[i];
                vx += tremor_.amp_x[i] * (dw * std::sin(ax) + w * om * std::cos(ax));
                vy += tremor_.amp_y[i] * (dw * std::sin(ay) + w * om * std::cos(ay));
            }
        }
        return std::hypot(vx, vy);
    }

    // The hand's image scale at time t relative to hand_scale (1 without hand_scale_end).
    double relative_scale(double t) const {
        if (spec_.hand_scale_end <= 0) return 1;
        return 1 + (spec_.hand_scale_end / spec_.hand_scale - 1) * progress(t);
    }

    int ts() const { return ts_; }
    int te() const { return te_; }
    bool retry() const { return te2_ > ts2_; }
    int retry_ts() const { return ts2_; }
    int retry_te() const { return te2_; }

private:
    // 1 at rest, 0 during the move, raised-cosine ramps in the rest frames next to it; `dw` is
    // its time derivative.
    void tremor_window(double t, double& w, double& dw) const {
        w = dw = 0;
        if (tremor_.freq_cpf.empty() || (t >= ts_ && t <= te_)) return;
        if (retry() && t >= ts2_ && t <= te2_) return;
        const double T = kJitterTaperFrames;
        // The nearer move: the first, or the retry once t is past the first's end.
        const bool second = retry() && t > te_ && t - te_ > ts2_ - t;
        const int a = second ? ts2_ : ts_, b = second ? te2_ : te_;
        const double gap = t < a ? a - t : t - b;
        if (gap >= T) {
            w = 1;
            return;
        }
        w = 0.5 * (1 - std::cos(kPi * gap / T));
        dw = 0.5 * kPi / T * std::sin(kPi * gap / T) * (t < a ? -1 : 1);
    }

    GestureSpec spec_;
    Tremor tremor_;
    double start_x_ = 0, start_y_ = 0;
    int ts_ = 0, te_ = 0;
    int ts2_ = 0, te2_ = 0;  // the retry, when there is one
};

// --- output ------------------------------------------------------------------------------------

// Gain, noise, rounding and clamping: the camera's side of the picture.
Frame expose(const std::vector<double>& radiance, const Illumination& light, int width,
             int height, int frames, int t, double noise_sigma, uint32_t seed) {
    const bool lit = light.gain_change_per_frame > 0 || light.flicker > 0 || light.moving_shadow ||
                     light.moving_spotlight;
    std::vector<double> gain;
    if (lit) gain = illumination_gain(light, width, height, frames, t, seed);
    Rng noise(seed, Stream::kNoise, uint64_t(t));
    Frame out(radiance.size());
    for (std::size_t p = 0; p < radiance.size(); ++p) {
        double v = radiance[p];
        if (lit) v *= gain[p];
        if (noise_sigma > 0) v += noise_sigma * noise.normal();
        out[p] = uint8_t(std::clamp(std::floor(v + 0.5), 0.0, 255.0));
    }
    return out;
}

}  // namespace

// --- public API --------------------------------------------------------------------------------

double ease_position(Ease e, double s) {
    s = std::clamp(s, 0.0, 1.0);
    switch (e) {
        case Ease::kLinear: return s;
        case Ease::kEaseIn: return s * s;
        case Ease::kEaseOut: return 1 - (1 - s) * (1 - s);
        case Ease::kEaseInOut: return smoothstep01(s);
        case Ease::kOvershoot: {
            constexpr double peak = 1.12, turn = 0.75;
            if (s <= turn) return peak * smoothstep01(s / turn);
            return peak - (peak - 1) * smoothstep01((s - turn) / (1 - turn));
        }
        case Ease::kTwoStage: {
            constexpr double mid = 0.6, a = 0.45, b = 0.55;
            if (s <= a) return mid * smoothstep01(s / a);
            if (s <= b) return mid;
            return mid + (1 - mid) * smoothstep01((s - b) / (1 - b));
        }
    }
    return s;
}

double ease_velocity(Ease e, double s) {
    if (s < 0 || s > 1) return 0;
    switch (e) {
        case Ease::kLinear: return 1;
        case Ease::kEaseIn: return 2 * s;
        case Ease::kEaseOut: return 2 * (1 - s);
        case Ease::kEaseInOut: return smoothstep01_velocity(s);
        case Ease::kOvershoot: {
            constexpr double peak = 1.12, turn = 0.75;
            if (s <= turn) return peak * smoothstep01_velocity(s / turn) / turn;
            return -(peak - 1) * smoothstep01_velocity((s - turn) / (1 - turn)) / (1 - turn);
        }
        case Ease::kTwoStage: {
            constexpr double mid = 0.6, a = 0.45, b = 0.55;
            if (s <= a) return mid * smoothstep01_velocity(s / a) / a;
            if (s <= b) return 0;
            return (1 - mid) * smoothstep01_velocity((s - b) / (1 - b)) / (1 - b);
        }
    }
    return 0;
}

const char* ease_name(Ease e) {
    switch (e) {
        case Ease::kLinear: return "linear";
        case Ease::kEaseIn: return "in";
        case Ease::kEaseOut: return "out";
        case Ease::kEaseInOut: return "inout";
        case Ease::kOvershoot: return "overshoot";
        case Ease::kTwoStage: return "twostage";
    }
    return "?";
}

std::optional<Ease> parse_ease(const std::string& name) {
    for (Ease e : {Ease::kLinear, Ease::kEaseIn, Ease::kEaseOut, Ease::kEaseInOut,
                   Ease::kOvershoot, Ease::kTwoStage})
        if (name == ease_name(e)) return e;
    return std::nullopt;
}

std::vector<double> illumination_gain(const Illumination& light, int width, int height,
                                      int frames, int t, uint32_t seed) {
    std::vector<double> gain(std::size_t(width) * height, 1.0);
    Rng rng(seed, Stream::kIllumination);
    // Draw every parameter whether used or not, so switching one effect on leaves the others'
    // geometry unchanged.
    const double wave_theta = rng.uniform(0, 2 * kPi), wave_phase = rng.uniform(0, 2 * kPi);
    const double shadow_theta = rng.uniform(0, 2 * kPi);
    const double spot_phase = rng.uniform(0, 2 * kPi);
    const double span = std::max(1, frames - 1);
    const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;

    if (light.gain_change_per_frame > 0) {
        // log gain = B sin(W t + phase(x, y)): between frames t and t+1 it changes by
        // 2 B sin(W/2) cos(...), at most log(1 + a); over the frame the spatial phase spans at
        // least pi, so that bound is reached somewhere in every frame pair.
        const double omega = 2 * kPi / 12;  // 12-frame period
        const double b = std::log1p(light.gain_change_per_frame) / (2 * std::sin(omega / 2));
        const double k = 2 * kPi / (1.5 * std::max(width, height));
        const double kx = k * std::cos(wave_theta), ky = k * std::sin(wave_theta);
        for (int j = 0; j < height; ++j)
            for (int i = 0; i < width; ++i)
                gain[std::size_t(j) * width + i] *=
                    std::exp(b * std::sin(omega * t + kx * i + ky * j + wave_phase));
    }
    if (light.moving_shadow) {
        const double nx = std::cos(shadow_theta), ny = std::sin(shadow_theta);
        const double extent = std::abs(width * nx) + std::abs(height * ny);
        const double half = 0.15 * extent, soft = 0.05 * extent;
        const double centre = -(extent / 2 + half + soft) + (extent + 2 * (half + soft)) * t / span;
        for (int j = 0; j < height; ++j)
            for (int i = 0; i < width; ++i) {
                const double d = (i - cx) * nx + (j - cy) * ny - centre;
                const double band = 1 - smoothstep(half - soft, half + soft, std::abs(d));
                gain[std::size_t(j) * width + i] *= 1 - 0.45 * band;
            }
    }
    if (light.moving_spotlight) {
        const double a = 2 * kPi * t / span + spot_phase;
        const double sx = cx + 0.3 * width * std::cos(a), sy = cy + 0.3 * height * std::sin(a);
        const double sigma = 0.12 * (width + height) / 2;
        for (int j = 0; j < height; ++j)
            for (int i = 0; i < width; ++i) {
                const double r2 = (i - sx) * (i - sx) + (j - sy) * (j - sy);
                gain[std::size_t(j) * width + i] *= 1 + 0.6 * std::exp(-r2 / (2 * sigma * sigma));
            }
    }
    if (light.flicker > 0) {
        Rng f(seed, Stream::kFlicker, uint64_t(t));
        const double g = 1 + light.flicker * f.uniform(-1, 1);
        for (double& v : gain) v *= g;
    }
    return gain;
}

// The unsigned timing of the move from frame ts to te (Gesture::timing_abs): palm travel per
// interval over the path length; towards or away from the camera, the ease itself (a pure scale
// change has no palm travel to measure it by), counted unsigned like the travel.
static std::vector<double> unsigned_timing(const GestureSpec& spec, const Gesture& g, int ts, int te) {
    std::vector<double> p;
    double total = 0;
    for (int i = 1; i <= te - ts; ++i) {
        const double s0 = double(i - 1) / spec.move_frames, s1 = double(i) / spec.move_frames;
        const std::size_t a = std::size_t(ts + i - 1), b = std::size_t(ts + i);
        p.push_back(spec.hand_scale_end > 0 ? std::fabs(ease_position(spec.ease, s1) - ease_position(spec.ease, s0))
                                            : std::hypot(g.x[b] - g.x[a], g.y[b] - g.y[a]));
        total += p.back();
    }
    if (total > 0)
        for (double& v : p) v /= total;
    return p;
}

Gesture render_gesture(const GestureSpec& spec_in) {
    GestureSpec spec = spec_in;
    spec.rest_before = std::max(0, spec.rest_before);
    spec.move_frames = std::max(1, spec.move_frames);
    spec.rest_after = std::max(1, spec.rest_after);
    const int w = spec.width, h = spec.height;
    spec.retry_after = std::max(0, spec.retry_after);
    const int frames = spec.rest_before + spec.move_frames + spec.rest_after +
                       (spec.retry_after > 0 ? spec.retry_after + spec.move_frames : 0);
    const Trajectory path(spec);

    Gesture g;
    g.width = w;
    g.height = h;
    g.fps = spec.fps;
    g.ts = path.ts();
    g.te = path.te();
    for (int t = 0; t < frames; ++t) {
        double x, y;
        path.position(t, x, y);
        g.x.push_back(x);
        g.y.push_back(y);
        g.speed.push_back(path.speed(t));
    }
    for (int i = 1; i <= g.te - g.ts; ++i) {
        const double s0 = double(i - 1) / spec.move_frames, s1 = double(i) / spec.move_frames;
        g.timing.push_back(ease_position(spec.ease, s1) - ease_position(spec.ease, s0));
    }
    g.timing_abs = unsigned_timing(spec, g, g.ts, g.te);
    g.gestures.push_back({g.ts, g.te, g.timing_abs});
    if (path.retry()) g.gestures.push_back({path.retry_ts(), path.retry_te(), unsigned_timing(spec, g, path.retry_ts(), path.retry_te())});

    // The static background at sub-cell resolution, and its pixel averages.
    const int sw = w * kSub, sh = h * kSub;
    std::vector<double> bg_sub;
    std::vector<double> bg_pixel(std::size_t(w) * h, kBackgroundMean);
    if (spec.textured_background) {
        bg_sub = render_waves(background_waves(spec.seed, Stream::kBackground, h),
                              kBackgroundMean, sw, sh, -0.5, -0.5, 1.0 / kSub);
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                double sum = 0;
                for (int b = 0; b < kSub; ++b)
                    for (int a = 0; a < kSub; ++a)
                        sum += bg_sub[std::size_t(j * kSub + b) * sw + i * kSub + a];
                bg_pixel[std::size_t(j) * w + i] = sum / (kSub * kSub);
            }
    }

    const double k = spec.hand_scale * h / 120.0;
    const HandRaster hand(k, spec.forearm, h, spec.seed);

    // Sub-frame instants for motion blur: spaced so the hand moves at most 1/kSub px apart.
    const double exposure = std::clamp(spec.exposure, 0.0, 1.0);
    int blur_steps = 1;
    if (exposure > 0) {
        const double vmax = *std::max_element(g.speed.begin(), g.speed.end());
        blur_steps = std::clamp(int(std::ceil(exposure * vmax * kSub)), 2, 64);
    }

    std::vector<double> radiance(bg_pixel.size());
    std::vector<double> hx(blur_steps), hy(blur_steps), hs(blur_steps);
    for (int t = 0; t < frames; ++t) {
        radiance = bg_pixel;
        double xmin = 1e30, xmax = -1e30, ymin = 1e30, ymax = -1e30;
        for (int s = 0; s < blur_steps; ++s) {
            const double ti = blur_steps == 1 ? t : t + exposure * ((s + 0.5) / blur_steps - 0.5);
            path.position(ti, hx[s], hy[s]);
            hs[s] = path.relative_scale(ti);
            xmin = std::min(xmin, hx[s] + hs[s] * hand.x_min());
            xmax = std::max(xmax, hx[s] + hs[s] * hand.x_max());
            ymin = std::min(ymin, hy[s] + hs[s] * hand.y_min());
            ymax = std::max(ymax, hy[s] + hs[s] * hand.y_max());
        }
        const int i0 = std::max(0, int(std::floor(xmin))), i1 = std::min(w, int(std::ceil(xmax)) + 2);
        const int j0 = std::max(0, int(std::floor(ymin))), j1 = std::min(h, int(std::ceil(ymax)) + 2);
        for (int j = j0; j < j1; ++j) {
            for (int i = i0; i < i1; ++i) {
                double sum = 0;
                bool touched = false;
                for (int b = 0; b < kSub; ++b) {
                    const double sy = j - 0.5 + (b + 0.5) / kSub;
                    for (int a = 0; a < kSub; ++a) {
                        const double sx = i - 0.5 + (a + 0.5) / kSub;
                        double alpha = 0, lum = 0;
                        for (int s = 0; s < blur_steps; ++s) {
                            double al, lu;
                            hand.fetch((sx - hx[s]) / hs[s], (sy - hy[s]) / hs[s], al, lu);
                            alpha += al;
                            lum += lu;
                        }
                        alpha /= blur_steps;
                        lum /= blur_steps;
                        touched |= alpha > 0;
                        const double bg = spec.textured_background
                                              ? bg_sub[std::size_t(j * kSub + b) * sw + i * kSub + a]
                                              : kBackgroundMean;
                        sum += bg * (1 - alpha) + lum;
                    }
                }
                if (touched) radiance[std::size_t(j) * w + i] = sum / (kSub * kSub);
            }
        }
        g.frames.push_back(expose(radiance, spec.light, w, h, frames, t, spec.noise_sigma, spec.seed));
    }
    return g;
}

std::vector<Frame> render_translation(const TranslationSpec& spec) {
    const auto waves = background_waves(spec.seed, Stream::kTranslation, spec.height);
    std::vector<Frame> out;
    for (int t = 0; t < spec.frames; ++t) {
        // Frame t shows the texture moved by (u t, v t): sample it at (x - u t, y - v t).
        const auto radiance = render_waves(waves, kBackgroundMean, spec.width, spec.height,
                                           -0.5 - spec.u * t, -0.5 - spec.v * t, 1.0);
        out.push_back(expose(radiance, spec.light, spec.width, spec.height, spec.frames, t,
                             spec.noise_sigma, spec.seed));
    }
    return out;
}

double pearson_r(const std::vector<double>& a, const std::vector<double>& b) {
    const std::size_t n = a.size();
    if (n != b.size() || n < 2) return std::numeric_limits<double>::quiet_NaN();
    double ma = 0, mb = 0;
    for (std::size_t i = 0; i < n; ++i) {
        ma += a[i];
        mb += b[i];
    }
    ma /= double(n);
    mb /= double(n);
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    if (saa <= 0 || sbb <= 0) return std::numeric_limits<double>::quiet_NaN();
    return sab / std::sqrt(saa * sbb);
}

double timing_r(const std::vector<double>& measured, const std::vector<double>& truth,
                Align align) {
    const std::size_t n = std::max(measured.size(), truth.size());
    auto pad = [&](const std::vector<double>& v) {
        std::vector<double> out(n, 0.0);
        const std::size_t offset = align == Align::kStart ? 0 : n - v.size();
        std::copy(v.begin(), v.end(), out.begin() + std::ptrdiff_t(offset));
        return out;
    };
    return pearson_r(pad(measured), pad(truth));
}

Align paper_alignment(Ease e) { return e == Ease::kEaseIn ? Align::kEnd : Align::kStart; }

}  // namespace easecam::synth
