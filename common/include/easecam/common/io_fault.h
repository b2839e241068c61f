// A seam in the durable-write path of the take store (and of Y4mWriter, which writes its
// frames): every step that puts bytes or names on the disk asks io_fault::proceed() first, and
// takes the same error path as when the system call itself fails. Without an injector (always,
// outside tests) that costs one atomic load. A fault test's injector fails chosen steps with an
// errno (EIO, ENOSPC), delays them (slow storage), or ends the process there (a power cut at
// exactly that step). See tests/faults/ and docs/reliability.md.
#pragma once

namespace easecam::io_fault {

enum class Op {
    kCreate,   // open(O_CREAT) of a file
    kWrite,    // write(), or a stdio flush
    kSync,     // fsync() of a file
    kSyncDir,  // fsync() of a directory (makes a create or rename durable)
    kRename,   // rename(): the commit points
    kMkdir,    // mkdir()
    kRemove,   // unlink() or a recursive removal
};
const char* op_name(Op op);

// Returns 0 to let the step happen, else the errno it fails with. Called from any thread.
using Injector = int (*)(Op op, const char* path, void* context);
// Installs (or, with nullptr, removes) the process's injector.
void install(Injector injector, void* context);

// False, with errno set, when the step is to fail; true otherwise (the caller then does it).
bool proceed(Op op, const char* path);

}  // namespace easecam::io_fault
