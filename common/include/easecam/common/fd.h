// RAII for POSIX file descriptors, and the few durable-write helpers the take store and the
// firmware share (write everything, fsync a file or a directory).
#pragma once

#include <sys/stat.h>
#include <sys/types.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "easecam/common/expected.h"

namespace easecam {

class UniqueFd {
public:
    UniqueFd() = default;
    explicit UniqueFd(int fd) : fd_(fd) {}
    UniqueFd(const UniqueFd&) = delete;
    UniqueFd& operator=(const UniqueFd&) = delete;
    UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    UniqueFd& operator=(UniqueFd&& other) noexcept {
        if (this != &other) reset(std::exchange(other.fd_, -1));
        return *this;
    }
    ~UniqueFd() { reset(); }

    int get() const { return fd_; }
    bool valid() const { return fd_ >= 0; }
    explicit operator bool() const { return valid(); }
    int release() { return std::exchange(fd_, -1); }
    void reset(int fd = -1);

private:
    int fd_ = -1;
};

// "a folder", "a character device", "a FIFO", ...: what a file of st_mode `mode` is, for messages.
const char* file_kind(mode_t mode);

// "<what> '<path>': <strerror(errno)>", the one shape of an I/O error message.
Error errno_error(std::string_view what, const std::string& path);

// The durable-write steps, each through the io_fault seam (easecam/common/io_fault.h).
// create_file: open(path, O_WRONLY | O_CREAT | O_CLOEXEC | flags, 0644); -1 with errno on failure.
int create_file(const std::string& path, int flags);
Status sync_file(int fd, const std::string& path);                // fsync
Status rename_file(const std::string& from, const std::string& to);  // rename; errors name `to`

// Writes all of `bytes` (retrying short writes and EINTR).
Status write_all(int fd, std::string_view bytes, const std::string& path_for_errors);

// fsync of a directory, so that a rename or a create inside it survives a power cut.
Status fsync_dir(const std::string& dir);

// Writes `bytes` to `path` so that a crash leaves either the old file or the new one: a temp
// file next to it, fsync, rename over, directory fsync.
Status write_file_atomic(const std::string& path, std::string_view bytes);

// Opens `path` read-only if it is a regular file (a symlink to one is fine), filling `st`; a
// device node, FIFO, socket or folder is refused by name. The open is O_NONBLOCK, so a FIFO
// without a writer does not hang it; the flag is cleared again on the regular file.
Expected<UniqueFd> open_regular_file(const std::string& path, struct stat* st = nullptr);

// Reads a whole regular file (open_regular_file) of at most `max_bytes`, refusing a larger one
// before reading it (or, for a file that grows meanwhile, once past the limit): every reader of a file a user or a device
// hands us goes through here with a limit fitting what it reads.
Expected<std::string> read_regular_file(const std::string& path, std::size_t max_bytes);

// The limit of the small text files nobody gave a tighter one (configuration, scripts,
// next-id): 16 MiB, a thousand times the largest real one.
inline constexpr std::size_t kSmallFileLimit = 16u << 20;

// read_regular_file(path, kSmallFileLimit).
Expected<std::string> read_file(const std::string& path);

}  // namespace easecam
