// The web page's files (host_tool/web/), compiled into the binary by the build
// (cmake/EmbedWebAssets.cmake writes web_assets.cpp), so `easecam serve` needs no files beside
// it and loads nothing from outside the machine.
#pragma once

#include <cstddef>
#include <string_view>

namespace easecam::host {

struct WebAsset {
    std::string_view path;          // "/index.html", "/app.js", ...
    std::string_view content_type;  // "text/html; charset=utf-8", ...
    std::string_view bytes;
};

// The embedded files, or nullptr when `path` is none of them.
const WebAsset* find_web_asset(std::string_view path);

}  // namespace easecam::host
