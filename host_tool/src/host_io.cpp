#include "host_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "easecam/common/fd.h"

namespace easecam::host {

std::string message_prefix(const std::string& command) {
    return command.empty() ? "easecam: " : "easecam " + command + ": ";
}

int report_error(const std::string& command, const std::string& message, int code) {
    std::fprintf(stderr, "%s%s\n", message_prefix(command).c_str(), message.c_str());
    return code;
}

namespace {

CLI::Validator number_check(bool zero_allowed) {
    return CLI::Validator(
        [zero_allowed](std::string& text) {
            double v = 0;
            const bool ok = CLI::detail::lexical_cast(text, v) && (zero_allowed ? v >= 0 : v > 0);
            return ok ? std::string()
                      : std::string(zero_allowed ? "must be a number of at least 0" : "must be a number above 0") +
                            ", not '" + text + "'";
        },
        zero_allowed ? "NONNEGATIVE" : "POSITIVE");
}

}  // namespace

CLI::Validator positive_number() { return number_check(false); }
CLI::Validator non_negative_number() { return number_check(true); }

CLI::Validator non_empty_name(const std::string& what) {
    return CLI::Validator(
        [what](std::string& value) {
            return value.empty() ? "the " + what + " name is empty" : std::string();
        },
        "NAME");
}

namespace {

// A character device (/dev/null, a terminal) or a FIFO is written in place: replacing it with a
// regular file would break it for everyone else (as root, /dev/null for the whole system).
Status write_in_place(const std::string& path, const std::string& content, mode_t mode) {
    // O_NONBLOCK: a FIFO nobody reads would block the open forever; it fails with ENXIO instead.
    UniqueFd fd(::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC));
    if (!fd) {
        if (errno == ENXIO && S_ISFIFO(mode))
            return make_error(path + ": is a FIFO that nobody reads; start its reader first, then write to it");
        return make_error(path + ": cannot open (" + std::strerror(errno) + ")");
    }
    const int flags = ::fcntl(fd.get(), F_GETFL);  // once open, writes wait for the reader as usual
    if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK) != 0)
        return make_error(path + ": cannot open (" + std::strerror(errno) + ")");
    if (Status s = write_all(fd.get(), content, path); !s) return s;
    return {};
}

}  // namespace

Status write_output(const std::string& path, const std::string& content) {
    if (path == "-") {
        if (std::fwrite(content.data(), 1, content.size(), stdout) != content.size() || std::fflush(stdout) != 0)
            return make_error("cannot write to standard output");
        return {};
    }
    if (path.empty()) return make_error("the output file name is empty (give a file name, or '-' for standard output)");
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
        if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return write_in_place(path, content, st.st_mode);
        return make_error(path + ": is " + file_kind(st.st_mode) + "; give a file name to write to");
    }
    const std::string tmp = path + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) return make_error(path + ": cannot create (" + std::strerror(errno) + ")");
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        out.flush();
        if (!out) {
            const std::string why = std::strerror(errno);
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            return make_error(path + ": write failed (" + why + ")");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        const std::string why = ec.message();  // before remove() reuses ec ("Success")
        std::filesystem::remove(tmp, ec);
        return make_error(path + ": cannot replace (" + why + ")");
    }
    return {};
}

}  // namespace easecam::host
