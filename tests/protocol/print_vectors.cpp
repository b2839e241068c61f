// Prints the `msg` lines of tests/protocol/vectors.txt from the sample messages (samples.cpp).
// Run it only when the protocol deliberately changes (and bump kProtocolVersion then):
//   build/tests/easecam_protocol_vectors   and paste over the msg section.
#include <cstdio>

#include "protocol/samples.h"

int main() {
    for (const auto& s : easecam::test::sample_frames())
        std::printf("msg %s %u %s\n", s.name.c_str(), unsigned(s.request_id),
                    easecam::test::to_hex(s.wire).c_str());
    return 0;
}
