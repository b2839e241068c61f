// Fuzz target: the host tool reading a take it did not make (pulled from a device, copied, sent
// by someone). The first byte chooses the form of the rest: 0 a take folder (analysis.json with a
// MANIFEST made to match) through `easecam show`, `show --json` and `curve`; 1 an analysis or
// curve JSON file and 2 a CSV curve, through `easecam curve` (load_take, the one TAKE loader).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "easecam/common/take_store.h"
#include "fuzz_support.h"
#include "fuzz_targets.h"

namespace easecam::fuzz {

namespace {

// The commands print their results; only the process's survival matters, so their standard
// output goes to /dev/null for the call (and comes back: the regression test prints after).
int run_easecam(std::vector<std::string> args) {
    CLI::App app{"easecam"};
    app.require_subcommand(1);
    host::CommandResult result;
    host::register_show(app, result);
    host::register_curve(app, result);
    std::vector<char*> argv{const_cast<char*>("easecam")};
    for (std::string& a : args) argv.push_back(a.data());
    std::fflush(stdout);
    const int saved = ::dup(STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    ::dup2(null, STDOUT_FILENO);
    ::close(null);
    try {
        app.parse(static_cast<int>(argv.size()), argv.data());
    } catch (const CLI::ParseError&) {
        result.exit_code = host::kExitUsage;
    }
    std::fflush(stdout);
    ::dup2(saved, STDOUT_FILENO);
    ::close(saved);
    return result.exit_code;
}

}  // namespace

int host_take(const uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::string_view body = as_text(data + 1, size - 1);
    switch (data[0] % 3) {
        case 0: {
            static const std::string dir = scratch_dir() + "/host/take-000001";
            static const bool made = (::mkdir((scratch_dir() + "/host").c_str(), 0755), ::mkdir(dir.c_str(), 0755), true);
            (void)made;
            const std::string analysis = put_file("host/take-000001/analysis.json", body);
            auto entry = store::checksum_file(analysis, store::kAnalysisFile);
            if (!entry) return 0;
            store::Manifest manifest;
            manifest.id = 1;
            manifest.files.push_back(entry.value());
            put_file("host/take-000001/MANIFEST", store::format_manifest(manifest));
            run_easecam({"show", dir});
            run_easecam({"show", "--json", dir});
            run_easecam({"curve", dir});
            break;
        }
        case 1: run_easecam({"curve", put_file("input.json", body)}); break;
        case 2: run_easecam({"curve", put_file("input.csv", body)}); break;
    }
    return 0;
}

}  // namespace easecam::fuzz
