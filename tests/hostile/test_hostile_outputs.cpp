// Hostile tests (label hostile): where the host tool writes. An output named over a device node
// or a FIFO was replaced by a regular file (docs/reliability.md; as root, `-o /dev/null` broke
// the system); a folder or an empty name said "cannot replace (Success)" (defect 14).
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "easecam/common/fd.h"
#include "hostile/hostile_support.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;
using namespace easecam::test::hostile;

namespace {

mode_t kind_of(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0 ? (st.st_mode & S_IFMT) : 0;
}

// What a command writes into a FIFO, read as it arrives: the reader is open (non-blocking)
// before the command starts, so a command that opens the FIFO does not block, and one that
// replaces it instead leaves the reader with nothing (and the test does not hang).
struct FifoResult {
    int status = -1;
    std::string data;
};
FifoResult run_into_fifo(const ScratchDir& dir, const std::string& fifo, const std::vector<std::string>& argv) {
    FifoResult r;
    UniqueFd reader(::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
    if (!reader) return r;
    Child child(argv, dir / "fifo-cmd.out", dir / "fifo-cmd.err");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    bool exited = false;
    while (std::chrono::steady_clock::now() < deadline) {
        pollfd p{reader.get(), POLLIN, 0};
        ::poll(&p, 1, 20);
        char buf[4096];
        const ssize_t n = ::read(reader.get(), buf, sizeof buf);
        if (n > 0) {
            r.data.append(buf, static_cast<std::size_t>(n));
            continue;
        }
        if (exited) break;  // one more read after the exit drained what was left
        if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // no writer yet
        if (r.status = child.wait(0); r.status >= 0) exited = true;
    }
    return r;
}

bool make_null_device(const std::string& path) {
    // As root (CI): a character device like /dev/null (1,3) of our own, so that a tool that
    // replaces it breaks nothing but the test.
    return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0;
}

}  // namespace

TEST_GROUP(HostileOutputs) {
    std::unique_ptr<ScratchDir> dir;
    std::string curve;
    void setup() override {
        dir = std::make_unique<ScratchDir>("easecam-hostile-out");
        curve = write_small_curve(*dir);
    }
    void teardown() override { dir.reset(); }
};

TEST(HostileOutputs, ExportCurveAndApplyWriteThroughADeviceNodeWithoutReplacingIt) {
    const std::string node = *dir / "null";
    if (!make_null_device(node)) {
        std::printf("\nSKIPPED %s: mknod needs root (%s)\n", "HostileOutputs device node", std::strerror(errno));
        return;
    }
    const std::vector<std::vector<std::string>> commands = {
        {"export", curve, "--format", "csv", "--from", "0", "--to", "1", "-o", node},
        {"curve", curve, "--json-out", node, "--csv-out", node},
        {"apply", curve, "--from", "0", "--to", "1", "-o", node},
    };
    for (const auto& args : commands) {
        auto r = run_command(host_tool(args), dir->path());
        CHECK_EQUAL_TEXT(0, r.status, (args[0] + ": " + r.err).c_str());
        CHECK_TRUE_TEXT(kind_of(node) == S_IFCHR, (args[0] + " replaced the device node with a file").c_str());
    }
}

TEST(HostileOutputs, ExtractWritesThroughADeviceNodeToo) {
    const std::string node = *dir / "null", video = *dir / "g.y4m";
    if (!make_null_device(node)) {
        std::printf("\nSKIPPED %s: mknod needs root (%s)\n", "HostileOutputs extract", std::strerror(errno));
        return;
    }
    make_gesture_video(video, "10,20,10");
    auto r = run_command(host_tool({"extract", video, "--json", "-o", node}), dir->path());
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    CHECK_TRUE_TEXT(kind_of(node) == S_IFCHR, "extract -o replaced the device node with a file");
}

TEST(HostileOutputs, AFifoWithAReaderGetsTheOutput) {
    const std::string fifo = *dir / "out.fifo";
    CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
    auto csv = run_into_fifo(*dir, fifo, host_tool({"curve", curve, "--csv-out", fifo}));
    CHECK_EQUAL_TEXT(0, csv.status, slurp(*dir / "fifo-cmd.err").c_str());
    STRCMP_CONTAINS("i,p,P\n1,0.25,0.25\n", csv.data.c_str());
    CHECK_TRUE_TEXT(kind_of(fifo) == S_IFIFO, "curve --csv-out replaced the FIFO with a file");

    auto exported = run_into_fifo(*dir, fifo, host_tool({"export", curve, "--format", "csv", "--from", "0", "--to",
                                                         "10", "-o", fifo}));
    CHECK_EQUAL_TEXT(0, exported.status, slurp(*dir / "fifo-cmd.err").c_str());
    STRCMP_CONTAINS(",10", exported.data.c_str());  // the end key
    CHECK_TRUE_TEXT(kind_of(fifo) == S_IFIFO, "export -o replaced the FIFO with a file");
}

TEST(HostileOutputs, AFifoNobodyReadsIsRefusedAtOnce) {
    const std::string fifo = *dir / "lonely.fifo";
    CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
    const auto start = std::chrono::steady_clock::now();
    auto r = run_command(host_tool({"apply", curve, "--from", "0", "--to", "1", "-o", fifo}), dir->path(), 20000);
    const auto seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK_TRUE_TEXT(r.status > 0, r.err.c_str());  // not killed by the timeout (-1), not 0
    STRCMP_CONTAINS("a FIFO that nobody reads", r.err.c_str());
    CHECK_TRUE_TEXT(seconds < 10, "apply -o waited for a reader");
    CHECK_TRUE_TEXT(kind_of(fifo) == S_IFIFO, "apply -o replaced the FIFO with a file");
}

TEST(HostileOutputs, AFolderOrAnEmptyNameIsRefusedWithAReason) {
    const std::string folder = *dir / "renders";
    CHECK_EQUAL(0, ::mkdir(folder.c_str(), 0755));
    auto into_folder = run_command(host_tool({"export", curve, "--format", "csv", "--from", "0", "--to", "1", "-o", folder}),
                                   dir->path());
    CHECK(into_folder.status != 0);
    STRCMP_CONTAINS("is a folder", into_folder.err.c_str());
    CHECK_FALSE_TEXT(into_folder.err.find("Success") != std::string::npos, into_folder.err.c_str());
    CHECK_TRUE(kind_of(folder) == S_IFDIR);

    for (const char* option : {"--json-out", "--csv-out"}) {
        auto empty = run_command(host_tool({"curve", curve, option, ""}), dir->path());
        CHECK_EQUAL_TEXT(2, empty.status, empty.err.c_str());
        STRCMP_CONTAINS("file name is empty", empty.err.c_str());
    }
    auto empty = run_command(host_tool({"export", curve, "--format", "csv", "--from", "0", "--to", "1", "-o", ""}),
                             dir->path());
    CHECK_EQUAL_TEXT(2, empty.status, empty.err.c_str());
    STRCMP_CONTAINS("output file name is empty", empty.err.c_str());
    CHECK_FALSE_TEXT(empty.err.find("Success") != std::string::npos, empty.err.c_str());
}

// `pull -o ''` used the default library without a word.
TEST(HostileOutputs, AnEmptyLibraryNameIsRefused) {
    const std::string library = *dir / "default-library";
    ::setenv("EASECAM_LIBRARY", library.c_str(), 1);
    for (const char* command : {"pull", "list", "rm"}) {
        std::vector<std::string> args{command, "--port", "/nonexistent", "-o", ""};
        if (std::string(command) == "rm") args.push_back("1");
        auto r = run_command(host_tool(args), dir->path());
        CHECK_EQUAL_TEXT(2, r.status, (std::string(command) + ": " + r.err).c_str());
        STRCMP_CONTAINS("library folder name is empty", r.err.c_str());
    }
    ::unsetenv("EASECAM_LIBRARY");
    CHECK_FALSE_TEXT(kind_of(library) != 0, "pull -o '' created the default library");
}
