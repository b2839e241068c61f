#include "fuzz_support.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "easecam/common/fd.h"

namespace easecam::fuzz {

namespace {

void remove_scratch() {
    std::error_code ec;
    std::filesystem::remove_all(scratch_dir(), ec);
}

}  // namespace

const std::string& scratch_dir() {
    static const std::string dir = [] {
        // Memory-backed where there is one: every input is a rewritten file, and on ext4 a
        // truncated-and-rewritten file is flushed at close, which costs 100x the parsing.
        const char* base = std::getenv("TMPDIR");
        std::error_code ec;
        const std::string root = std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
                                     ? "/dev/shm"
                                     : (base && *base ? base : "/tmp");
        std::string templ = root + "/easecam-fuzz-XXXXXX";
        if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed for " + templ);
        return templ;
    }();
    static const bool registered = (std::atexit(remove_scratch), true);
    (void)registered;
    return dir;
}

std::string put_file(std::string_view name, std::string_view bytes) {
    std::string path = scratch_dir() + "/" + std::string(name);
    UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (!fd || !write_all(fd.get(), bytes, path)) throw std::runtime_error("cannot write " + path);
    return path;
}

}  // namespace easecam::fuzz
