#include "easecam/common/io_fault.h"

#include <atomic>
#include <cerrno>

namespace easecam::io_fault {

namespace {

struct Installed {
    Injector injector;
    void* context;
};
// Replaced whole, so a reader on another thread (the analysis worker) sees a matching pair.
std::atomic<const Installed*> g_installed{nullptr};
Installed g_slots[2];
int g_next_slot = 0;

}  // namespace

const char* op_name(Op op) {
    switch (op) {
        case Op::kCreate: return "create";
        case Op::kWrite: return "write";
        case Op::kSync: return "fsync";
        case Op::kSyncDir: return "fsync-dir";
        case Op::kRename: return "rename";
        case Op::kMkdir: return "mkdir";
        case Op::kRemove: return "remove";
    }
    return "?";
}

void install(Injector injector, void* context) {
    if (!injector) {
        g_installed.store(nullptr, std::memory_order_release);
        return;
    }
    Installed& slot = g_slots[g_next_slot];
    g_next_slot ^= 1;
    slot = {injector, context};
    g_installed.store(&slot, std::memory_order_release);
}

bool proceed(Op op, const char* path) {
    const Installed* i = g_installed.load(std::memory_order_acquire);
    if (!i) return true;
    const int err = i->injector(op, path, i->context);
    if (err == 0) return true;
    errno = err;
    return false;
}

}  // namespace easecam::io_fault
