#include "eval/dense_flow.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "easecam/common/y4m.h"

namespace easecam::eval {

namespace {

constexpr float kFloTag = 202021.25f;
constexpr float kUnknownFlow = 1e9f;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

}  // namespace

DenseFlow::DenseFlow(int w, int h)
    : width(w), height(h), u(static_cast<std::size_t>(w) * h, kNaN), v(static_cast<std::size_t>(w) * h, kNaN) {}

bool DenseFlow::known(int x, int y) const { return std::isfinite(u_at(x, y)) && std::isfinite(v_at(x, y)); }

Expected<DenseFlow> read_flo(const std::string& path) {
    media::FilePtr f(std::fopen(path.c_str(), "rb"));
    if (!f) return make_error(path + ": cannot open");
    float tag = 0;
    int32_t dims[2] = {0, 0};
    if (std::fread(&tag, 4, 1, f.get()) != 1 || std::fread(dims, 4, 2, f.get()) != 2)
        return make_error(path + ": truncated .flo header");
    if (tag != kFloTag) return make_error(path + ": not a .flo file (tag is not PIEH)");
    if (dims[0] <= 0 || dims[1] <= 0 || dims[0] > 100000 || dims[1] > 100000)
        return make_error(path + ": implausible .flo size " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]));
    DenseFlow out(dims[0], dims[1]);
    std::vector<float> row(static_cast<std::size_t>(dims[0]) * 2);
    for (int y = 0; y < dims[1]; ++y) {
        if (std::fread(row.data(), sizeof(float), row.size(), f.get()) != row.size())
            return make_error(path + ": truncated .flo data at row " + std::to_string(y));
        for (int x = 0; x < dims[0]; ++x) {
            const float u = row[static_cast<std::size_t>(2 * x)], v = row[static_cast<std::size_t>(2 * x + 1)];
            const bool unknown = !(std::fabs(u) <= kUnknownFlow) || !(std::fabs(v) <= kUnknownFlow);
            out.u_at(x, y) = unknown ? kNaN : u;
            out.v_at(x, y) = unknown ? kNaN : v;
        }
    }
    return out;
}

DenseFlow from_engine(const algo::FlowField& field, algo::Rect region) {
    DenseFlow out(field.width(), field.height());
    for (int y = region.y; y < region.y + region.h; ++y)
        for (int x = region.x; x < region.x + region.w; ++x) {
            out.u_at(x, y) = static_cast<float>(field.u_q8.at(x, y) / 256.0);
            out.v_at(x, y) = static_cast<float>(field.v_q8.at(x, y) / 256.0);
        }
    return out;
}

FlowErrors flow_errors(const DenseFlow& est, const DenseFlow& truth, algo::Rect region,
                       const std::vector<uint8_t>* mask) {
    FlowErrors e;
    double sum_epe = 0, sum_ae = 0;
    for (int y = region.y; y < region.y + region.h; ++y)
        for (int x = region.x; x < region.x + region.w; ++x) {
            if (!truth.known(x, y)) continue;
            if (mask && (*mask)[static_cast<std::size_t>(y) * truth.width + x] == 0) continue;
            if (!est.known(x, y)) {
                ++e.skipped;
                continue;
            }
            const double u = est.u_at(x, y), v = est.v_at(x, y);
            const double ug = truth.u_at(x, y), vg = truth.v_at(x, y);
            sum_epe += std::hypot(u - ug, v - vg);
            const double c = (u * ug + v * vg + 1.0) / std::sqrt((u * u + v * v + 1.0) * (ug * ug + vg * vg + 1.0));
            sum_ae += std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
            ++e.pixels;
        }
    if (e.pixels > 0) {
        e.epe = sum_epe / static_cast<double>(e.pixels);
        e.angular_deg = sum_ae / static_cast<double>(e.pixels);
    } else {
        e.epe = e.angular_deg = std::numeric_limits<double>::quiet_NaN();
    }
    return e;
}

double window_speed(const DenseFlow& flow, algo::Rect win, int cell) {
    if (cell >= win.w || cell >= win.h) cell = 1;
    const int step = cell > 1 ? cell / 2 : 1;
    std::vector<double> speeds;
    for (int y0 = win.y; y0 + cell <= win.y + win.h; y0 += step)
        for (int x0 = win.x; x0 + cell <= win.x + win.w; x0 += step) {
            double su = 0, sv = 0;
            int n = 0;
            for (int y = y0; y < y0 + cell; ++y)
                for (int x = x0; x < x0 + cell; ++x)
                    if (flow.known(x, y)) {
                        su += flow.u_at(x, y);
                        sv += flow.v_at(x, y);
                        ++n;
                    }
            if (n > 0) speeds.push_back(std::hypot(su / n, sv / n));
        }
    if (speeds.empty()) return std::numeric_limits<double>::quiet_NaN();
    const std::size_t top = std::min<std::size_t>(9, speeds.size());
    std::partial_sort(speeds.begin(), speeds.begin() + static_cast<std::ptrdiff_t>(top), speeds.end(),
                      std::greater<>());
    return speeds[top / 2];
}

algo::Rect window_around(double x, double y, int w, int h, int image_w, int image_h) {
    algo::Rect r{0, 0, w, h};
    r.x = std::clamp(static_cast<int>(std::floor(x + 0.5)) - w / 2, 0, image_w - w);
    r.y = std::clamp(static_cast<int>(std::floor(y + 0.5)) - h / 2, 0, image_h - h);
    return r;
}

double median(std::vector<double> values) {
    values.erase(std::remove_if(values.begin(), values.end(), [](double d) { return !std::isfinite(d); }),
                 values.end());
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    const std::size_t mid = values.size() / 2;
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
    double m = values[mid];
    if (values.size() % 2 == 0) {
        const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
        m = (m + lower) / 2;
    }
    return m;
}

}  // namespace easecam::eval
