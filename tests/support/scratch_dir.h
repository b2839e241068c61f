// A fresh, empty folder under $TMPDIR (or /tmp) for one test, removed with everything in it
// when the object goes away.
#pragma once

#include <string>

namespace easecam::test {

class ScratchDir {
public:
    explicit ScratchDir(const char* tag = "easecam");
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    ~ScratchDir();
    const std::string& path() const { return path_; }
    std::string operator/(const std::string& name) const { return path_ + "/" + name; }

private:
    std::string path_;
};

// Whole-file helpers for tests.
std::string slurp(const std::string& path);
void spit(const std::string& path, const std::string& bytes);

}  // namespace easecam::test
