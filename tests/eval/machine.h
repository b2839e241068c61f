// One line naming the machine and build a measurement was taken on (CPU model, cores, compiler,
// build type, OpenCV version), printed beside every timing table.
#pragma once

#include <string>

namespace easecam::eval {

std::string machine_summary();

}  // namespace easecam::eval
