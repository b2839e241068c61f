// `easecam serve [--port-http N] [-L LIBRARY] [--open]`: the take library, the take view,
// compare, export and the appliance's live view as a web page on 127.0.0.1 (docs/web.md).
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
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
    if (args.open) {
        // The address is digits and punctuation only, so the shell sees nothing to expand.
        const std::string command = "xdg-open '" + server.address() + "' >/dev/null 2>&1 &";
        if (std::system(command.c_str()) != 0) report_error("serve", "warning: could not start a browser (xdg-open)");
    }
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
