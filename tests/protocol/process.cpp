#include "protocol/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace easecam::test {

bool path_exists(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0;
}

bool wait_for_path(const std::string& path, int timeout_ms) {
    for (int waited = 0; waited < timeout_ms; waited += 10) {
        if (path_exists(path)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return path_exists(path);
}

Child::Child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
}

Child::~Child() {
    if (pid_ <= 0 || status_ >= 0) return;
    terminate();
    if (wait(2000) < 0) {
        ::kill(pid_, SIGKILL);
        wait(2000);
    }
}

void Child::terminate() {
    if (pid_ > 0 && status_ < 0) ::kill(pid_, SIGTERM);
}

int Child::wait(int timeout_ms) {
    if (pid_ <= 0) return -1;
    if (status_ >= 0) return status_;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
        int st = 0;
        const pid_t r = ::waitpid(pid_, &st, WNOHANG);
        if (r == pid_) {
            status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
            return status_;
        }
        if (std::chrono::steady_clock::now() >= end) return -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

RunResult run_command(const std::vector<std::string>& argv, const std::string& scratch, int timeout_ms) {
    const std::string out = scratch + "/cmd.out", err = scratch + "/cmd.err";
    RunResult r;
    {
        Child c(argv, out, err);
        r.status = c.wait(timeout_ms);
        if (r.status < 0) c.terminate();
    }
    auto slurp = [](const std::string& p) {
        std::ifstream f(p);
        std::stringstream s;
        s << f.rdbuf();
        return s.str();
    };
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

}  // namespace easecam::test
