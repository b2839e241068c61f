// Fuzz target: the Y4M reader, used the ways easecam uses it: Y4mFileSource with random access
// (`easecam extract`, the analysis of a stored take) and sequential reads (the recorded camera).
#include <cstdint>
#include <string>
#include <vector>

#include "easecam/common/y4m.h"
#include "fuzz_support.h"
#include "fuzz_targets.h"

namespace easecam::fuzz {

int y4m_reader(const uint8_t* data, std::size_t size) {
    const std::string path = put_file("input.y4m", as_text(data, size));

    if (auto source = media::Y4mFileSource::open(path)) {
        const int n = source->frame_count();
        algo::GrayFrame frame;
        for (int i : {0, n - 1, n / 2, 0, n, -1})
            if (source->frame(i, frame)) {
                volatile uint8_t sink = frame.data[frame.width * frame.height - 1];  // the whole frame is there
                (void)sink;
            }
    }

    auto reader = media::Y4mReader::open(path);
    if (!reader) return 0;
    (void)reader->count_frames();
    const std::size_t frame_bytes = reader->info().luma_bytes();
    if (frame_bytes > size) return 0;  // no whole frame in the file: nothing to read (or allocate)
    std::vector<uint8_t> small(frame_bytes - 1);
    (void)reader->read_frame(small);  // too small a buffer is an error, not an overrun
    std::vector<uint8_t> luma(frame_bytes);
    for (int i = 0; i < 64; ++i) {
        auto got = reader->read_frame(luma);
        if (!got || !got.value()) break;
    }
    if (reader->seek(1)) (void)reader->read_frame(luma);
    return 0;
}

}  // namespace easecam::fuzz
