#include "easecam/common/fd.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "easecam/common/io_fault.h"

namespace easecam {

void UniqueFd::reset(int fd) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
}

const char* file_kind(mode_t mode) {
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISSOCK(mode)) return "a socket";
    if (S_ISREG(mode)) return "a regular file";
    return "a special file";
}

Error errno_error(std::string_view what, const std::string& path) {
    return make_error(std::string(what) + " '" + path + "': " + std::strerror(errno));
}

Status write_all(int fd, std::string_view bytes, const std::string& path_for_errors) {
    if (!io_fault::proceed(io_fault::Op::kWrite, path_for_errors.c_str()))
        return errno_error("cannot write", path_for_errors);
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno_error("cannot write", path_for_errors);
        }
        done += static_cast<std::size_t>(n);
    }
    return {};
}

Status fsync_dir(const std::string& dir) {
    UniqueFd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!fd) return errno_error("cannot open directory", dir);
    if (!io_fault::proceed(io_fault::Op::kSyncDir, dir.c_str()) || ::fsync(fd.get()) != 0)
        return errno_error("cannot sync directory", dir);
    return {};
}

int create_file(const std::string& path, int flags) {
    if (!io_fault::proceed(io_fault::Op::kCreate, path.c_str())) return -1;
    return ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | flags, 0644);
}

Status sync_file(int fd, const std::string& path) {
    if (!io_fault::proceed(io_fault::Op::kSync, path.c_str()) || ::fsync(fd) != 0)
        return errno_error("cannot sync", path);
    return {};
}

Status rename_file(const std::string& from, const std::string& to) {
    if (!io_fault::proceed(io_fault::Op::kRename, to.c_str()) || ::rename(from.c_str(), to.c_str()) != 0)
        return errno_error("cannot rename into", to);
    return {};
}

Status write_file_atomic(const std::string& path, std::string_view bytes) {
    const std::string tmp = path + ".tmp";
    {
        UniqueFd fd(create_file(tmp, O_TRUNC));
        if (!fd) return errno_error("cannot create", tmp);
        if (Status s = write_all(fd.get(), bytes, tmp); !s) return s;
        if (Status s = sync_file(fd.get(), tmp); !s) return s;
    }
    if (Status s = rename_file(tmp, path); !s) return s;
    const std::size_t slash = path.find_last_of('/');
    return fsync_dir(slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash)));
}

Expected<UniqueFd> open_regular_file(const std::string& path, struct stat* st_out) {
    UniqueFd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
    if (!fd) return errno_error("cannot open", path);
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) return errno_error("cannot stat", path);
    if (!S_ISREG(st.st_mode))
        return make_error("'" + path + "' is " + file_kind(st.st_mode) + ", not a regular file; refusing to read it");
    const int flags = ::fcntl(fd.get(), F_GETFL);
    if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK) != 0) return errno_error("cannot open", path);
    if (st_out) *st_out = st;
    return Expected<UniqueFd>(std::move(fd));
}

Expected<std::string> read_regular_file(const std::string& path, std::size_t max_bytes) {
    struct stat st {};
    auto opened = open_regular_file(path, &st);
    if (!opened) return opened.error();
    const UniqueFd fd = std::move(opened.value());
    const auto too_large = [&] {
        return make_error("'" + path + "' is larger than " + std::to_string(max_bytes) +
                          " bytes, the most this file may hold; refusing to read it");
    };
    if (static_cast<uint64_t>(st.st_size) > max_bytes) return too_large();
    std::string out;
    out.reserve(static_cast<std::size_t>(st.st_size));
    char buf[65536];
    for (;;) {
        const ssize_t n = ::read(fd.get(), buf, sizeof buf);
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno_error("cannot read", path);
        }
        if (n == 0) break;
        if (static_cast<std::size_t>(n) > max_bytes - out.size()) return too_large();  // grew meanwhile
        out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
}

Expected<std::string> read_file(const std::string& path) { return read_regular_file(path, kSmallFileLimit); }

}  // namespace easecam
