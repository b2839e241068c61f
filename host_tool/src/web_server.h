// `easecam serve`: the take library and the appliance's live view as a local web page
// (docs/web.md). An HTTP server (Debian's cpp-httplib) on 127.0.0.1 only, serving the page's
// HTML, CSS and JavaScript from the binary and a JSON API under /api/ that calls the same code
// as the command line: the take store, curve derivation, fit, eases, compare, export, the cut
// and the removal of takes, and the link client for LIVE notifications.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "easecam/common/expected.h"
#include "link_options.h"

namespace easecam::host {

struct ServeOptions {
    std::string library;                    // the library's folder (resolved: not empty)
    LinkOptions link;                       // the appliance, for the live view
    std::size_t max_body_bytes = 64 << 10;  // requests are small JSON objects
    int threads = 8;                        // requests served at once
};

class WebServer {
public:
    explicit WebServer(ServeOptions options);
    WebServer(const WebServer&) = delete;
    WebServer& operator=(const WebServer&) = delete;
    ~WebServer();

    // Binds 127.0.0.1:port (0: a free port the system picks); returns the port bound.
    Expected<int> bind(int port);
    // Serves until stop() is called (from another thread); bind() first.
    Status run();
    void stop();
    // "http://127.0.0.1:PORT/" once bound.
    std::string address() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace easecam::host
