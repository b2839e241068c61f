// OpenCV's dense flows, the peers a user would pick instead of easecam (Debian's libopencv-dev,
// one thread): DIS at its three presets and Farneback. Built only when OpenCV is found
// (EASECAM_HAVE_OPENCV); callers skip the peers with a message otherwise.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "eval/dense_flow.h"

namespace easecam::eval {

enum class Peer { kDisUltrafast, kDisFast, kDisMedium, kFarneback };
const char* peer_name(Peer p);  // "DIS ULTRAFAST", ...
std::vector<Peer> all_peers();

// True when this build has OpenCV; `peers_unavailable_reason()` says why not otherwise.
bool peers_available();
std::string peers_unavailable_reason();
// "OpenCV 4.6.0" (the library the peers come from), or empty.
std::string peers_version();

// OpenCV's imgcodecs reading an 8-bit gray image (PNG, TIFF) as it is, to cross-check the ffmpeg
// conversion; empty when OpenCV is absent or the file cannot be read.
std::vector<uint8_t> opencv_read_gray(const std::string& path, int& width, int& height);

// One peer, set up once and reused for many frame pairs (as a user would).
class PeerFlow {
public:
    explicit PeerFlow(Peer peer);
    ~PeerFlow();
    PeerFlow(const PeerFlow&) = delete;
    PeerFlow& operator=(const PeerFlow&) = delete;
    Peer peer() const { return peer_; }
    // Flow from `prev` to `next` (8-bit gray, stride = width) over the whole frame, px/frame.
    void compute(std::span<const uint8_t> prev, std::span<const uint8_t> next, int width, int height,
                 DenseFlow& out);

private:
    struct Impl;
    Peer peer_;
    std::unique_ptr<Impl> impl_;
};

}  // namespace easecam::eval
