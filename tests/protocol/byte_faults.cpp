#include "protocol/byte_faults.h"

namespace easecam::test {

void apply_faults(std::string_view in, const ByteFaults& f, std::mt19937& rng, std::string& out, FaultCounts& c) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (char ch : in) {
        ++c.bytes;
        if (f.insert > 0 && u(rng) < f.insert) {
            out.push_back(static_cast<char>(rng()));
            ++c.inserted;
        }
        if (f.drop > 0 && u(rng) < f.drop) {
            ++c.dropped;
            continue;
        }
        if (f.flip > 0 && u(rng) < f.flip) {
            ch = static_cast<char>(ch ^ (1 << (rng() % 8)));
            ++c.flipped;
        }
        out.push_back(ch);
        if (f.duplicate > 0 && u(rng) < f.duplicate) {
            out.push_back(ch);
            ++c.duplicated;
        }
    }
}

}  // namespace easecam::test
