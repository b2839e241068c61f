// `easecam serve [--port-http N] [-L LIBRARY] [--open]`: the take library, the take view,
// compare, export and the appliance's live view as a web page on 127.0.0.1 (docs/web.md).
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>


#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "commands.h"
#include "host_io.h"
#include "host_paths.h"
#include "link_options.h"
#include "web_server.h"

namespace easecam::host {

namespace {

struct ServeArgs {
    int port = 8421;
    std::string library;
    bool open = false;
    LinkOptions link;
};

// xdg-open ADDRESS, without a shell; reaped by a detached thread (the browser may stay open).
void open_in_browser(const std::string& address) {
    std::string program = "xdg-open", url = address;
    char* argv[] = {program.data(), url.data(), nullptr};
    // The browser must not inherit serve's blocked SIGINT and SIGTERM.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    pid_t pid = -1;
    const int failed = posix_spawnp(&pid, "xdg-open", nullptr, &attr, argv, environ);
    posix_spawnattr_destroy(&attr);
    if (failed != 0) {
        report_error("serve", "warning: could not start a browser (xdg-open); open " + address + " yourself");
        return;
    }
    std::thread([pid] {
        int status = 0;
        ::waitpid(pid, &status, 0);
    }).detach();
}

int run_serve(const ServeArgs& args) {
    ServeOptions options;
    options.library = library_or_default(args.library);
    options.link = args.link;
    // SIGINT and SIGTERM are taken by one thread (sigtimedwait) that stops the server: httplib's
    // stop() is not safe in a signal handler. Blocked before the server's threads start, so
    // they inherit the mask.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    WebServer server(options);
    auto port = server.bind(args.port);
    if (!port) return report_error("serve", port.error().message);
    std::printf("easecam serve: %s (library %s; Ctrl-C stops)\n", server.address().c_str(), options.library.c_str());
    std::fflush(stdout);
    if (args.open) open_in_browser(server.address());
    std::atomic<bool> done{false};
    std::thread waiter([&] {
        const timespec tick{0, 200'000'000};
        while (!done) {
            if (sigtimedwait(&stop_signals, nullptr, &tick) > 0) {
                server.stop();
                return;
            }
        }
    });
    const Status served = server.run();
    done = true;
    waiter.join();
    if (!served) return report_error("serve", served.error().message);
    return kExitOk;
}

}  // namespace

void register_serve(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ServeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "serve", "Browse, re-cut, compare and export takes, and watch the appliance live, in a web page on 127.0.0.1");
    cmd->add_option("--port-http", args->port, "TCP port on 127.0.0.1 (0: any free port, printed at start)")
        ->check(CLI::Range(0, 65535))
        ->capture_default_str();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_flag("--open", args->open, "Open the page in the desktop's browser (xdg-open)");
    add_link_options(*cmd, args->link);
    cmd->footer("Listens on 127.0.0.1 only. The live view connects to the appliance (--port, $EASECAM_PORT)\n"
                "only while the page asks for it. docs/web.md has the page and its API.");
    cmd->callback([args, &result] { result.exit_code = run_serve(*args); });
}

}  // namespace easecam::host
