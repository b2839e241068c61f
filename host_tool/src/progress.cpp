#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "link_options.h"

namespace easecam::host {

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

std::string ProgressBar::render(const PullProgress& p, double elapsed_s, int width) {
    const double frac = p.bytes_total ? std::min(1.0, double(p.bytes_done) / double(p.bytes_total)) : 1.0;
    const double rate = elapsed_s > 0.2 ? double(p.bytes_done) / elapsed_s : 0.0;
    char eta[32] = "--:--";
    if (rate > 0) {
        const auto left = static_cast<long>((double(p.bytes_total - std::min(p.bytes_total, p.bytes_done))) / rate + 0.5);
        std::snprintf(eta, sizeof eta, "%ld:%02ld", left / 60, left % 60);
    }
    char head[96];
    std::snprintf(head, sizeof head, "%s %s (%zu/%zu)", store::take_dir_name(p.take_id).c_str(), p.file.c_str(),
                  p.take_index + 1, p.take_count);
    char tail[80];
    std::snprintf(tail, sizeof tail, " %3d%% %9s/s ETA %s", static_cast<int>(frac * 100 + 0.5),
                  human_bytes(static_cast<uint64_t>(rate)).c_str(), eta);
    const int bar = std::max(10, width - static_cast<int>(std::string(head).size()) - static_cast<int>(std::string(tail).size()) - 4);
    const int fill = static_cast<int>(frac * bar + 0.5);
    std::string line = std::string(head) + " [" + std::string(std::size_t(fill), '#') +
                       std::string(std::size_t(bar - fill), '-') + "]" + tail;
    return line;
}

void ProgressBar::update(const PullProgress& p) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool last = p.bytes_done >= p.bytes_total;
    if (!last && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r%s\033[K", render(p, elapsed).c_str());
    std::fflush(stderr);
    drawn_ = true;
}

void ProgressBar::note(const std::string& line) {
    clear();
    std::fprintf(stdout, "%s\n", line.c_str());
    std::fflush(stdout);
}

void ProgressBar::clear() {
    if (!drawn_) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
}

}  // namespace easecam::host
