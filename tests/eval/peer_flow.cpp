#include "eval/peer_flow.h"

#ifdef EASECAM_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/tracking.hpp>
#endif

namespace easecam::eval {

const char* peer_name(Peer p) {
    switch (p) {
        case Peer::kDisUltrafast: return "DIS ULTRAFAST";
        case Peer::kDisFast: return "DIS FAST";
        case Peer::kDisMedium: return "DIS MEDIUM";
        case Peer::kFarneback: return "Farneback";
    }
    return "?";
}

std::vector<Peer> all_peers() { return {Peer::kDisUltrafast, Peer::kDisFast, Peer::kDisMedium, Peer::kFarneback}; }

#ifdef EASECAM_HAVE_OPENCV

bool peers_available() { return true; }
std::string peers_unavailable_reason() { return {}; }
std::string peers_version() { return std::string("OpenCV ") + CV_VERSION; }

std::vector<uint8_t> opencv_read_gray(const std::string& path, int& width, int& height) {
    const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (m.empty() || m.type() != CV_8UC1) return {};
    width = m.cols;
    height = m.rows;
    std::vector<uint8_t> out(static_cast<std::size_t>(width) * height);
    for (int y = 0; y < height; ++y) std::copy(m.ptr<uint8_t>(y), m.ptr<uint8_t>(y) + width, out.begin() + static_cast<std::ptrdiff_t>(y) * width);
    return out;
}

struct PeerFlow::Impl {
    cv::Ptr<cv::DenseOpticalFlow> flow;
    cv::Mat result;
};

PeerFlow::PeerFlow(Peer peer) : peer_(peer), impl_(std::make_unique<Impl>()) {
    cv::setNumThreads(1);  // the comparison is one core against one core
    switch (peer) {
        case Peer::kDisUltrafast: impl_->flow = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST); break;
        case Peer::kDisFast: impl_->flow = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST); break;
        case Peer::kDisMedium: impl_->flow = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM); break;
        case Peer::kFarneback:
            // OpenCV's defaults (5 levels, scale 0.5, window 13, 10 iterations, poly_n 5, sigma 1.1).
            impl_->flow = cv::FarnebackOpticalFlow::create();
            break;
    }
}

PeerFlow::~PeerFlow() = default;

void PeerFlow::compute(std::span<const uint8_t> prev, std::span<const uint8_t> next, int width, int height,
                       DenseFlow& out) {
    const cv::Mat a(height, width, CV_8UC1, const_cast<uint8_t*>(prev.data()));
    const cv::Mat b(height, width, CV_8UC1, const_cast<uint8_t*>(next.data()));
    impl_->flow->calc(a, b, impl_->result);
    if (out.width != width || out.height != height) out = DenseFlow(width, height);
    for (int y = 0; y < height; ++y) {
        const cv::Vec2f* row = impl_->result.ptr<cv::Vec2f>(y);
        for (int x = 0; x < width; ++x) {
            out.u_at(x, y) = row[x][0];
            out.v_at(x, y) = row[x][1];
        }
    }
}

#else

bool peers_available() { return false; }
std::string peers_unavailable_reason() {
    return "OpenCV was not found at configure time (scripts/install-deps.sh --with-opencv, then re-run cmake)";
}
std::string peers_version() { return {}; }
std::vector<uint8_t> opencv_read_gray(const std::string&, int&, int&) { return {}; }

struct PeerFlow::Impl {};
PeerFlow::PeerFlow(Peer peer) : peer_(peer) {}
PeerFlow::~PeerFlow() = default;
void PeerFlow::compute(std::span<const uint8_t>, std::span<const uint8_t>, int width, int height, DenseFlow& out) {
    out = DenseFlow(width, height);
}

#endif

}  // namespace easecam::eval
