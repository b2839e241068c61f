// A qemu-user TCG plugin that counts the guest instructions executed between the first and the
// second call of easecam_count_mark() (tests/bench/easecam_count.cpp), for aarch64 instruction
// counts under qemu-aarch64 (scripts/count-instructions.sh --aarch64). Debian's qemu-user is
// built with plugin support but ships no plugins, and no -dev package has qemu-plugin.h; the few
// declarations this plugin needs are written out below from QEMU's documented plugin API,
// version 1 (QEMU 7.2, Debian 12). Build: g++ -shared -fPIC -O2 -o insn_count.so this file.
//
// Counting: every translated block adds its instruction count to one counter when it runs
// (an inline add: no callback per block, so the counting costs little). The block that starts
// easecam_count_mark() gets a callback that snapshots the counter; the count is the difference
// between the two snapshots. One vCPU (the counted program is single-threaded).
#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

extern "C" {
typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
struct qemu_info_t;  // only passed through
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, qemu_plugin_tb* tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void* userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void* userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
void qemu_plugin_register_vcpu_tb_exec_cb(qemu_plugin_tb* tb, qemu_plugin_vcpu_udata_cb_t cb,
                                          qemu_plugin_cb_flags flags, void* userdata);
void qemu_plugin_register_vcpu_tb_exec_inline(qemu_plugin_tb* tb, qemu_plugin_op op, void* ptr, uint64_t imm);
size_t qemu_plugin_tb_n_insns(const qemu_plugin_tb* tb);
uint64_t qemu_plugin_tb_vaddr(const qemu_plugin_tb* tb);
qemu_plugin_insn* qemu_plugin_tb_get_insn(const qemu_plugin_tb* tb, size_t idx);
const char* qemu_plugin_insn_symbol(const qemu_plugin_insn* insn);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void* userdata);
void qemu_plugin_outs(const char* string);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;  // the API this plugin was written to
}

namespace {

constexpr const char* kMark = "easecam_count_mark";
uint64_t executed = 0;     // every guest instruction run so far
uint64_t snapshot[2] = {}; // `executed` at the first and second mark
int marks = 0;

void on_mark(unsigned int, void*) {
    if (marks < 2) snapshot[marks] = executed;
    ++marks;
}

void on_translate(qemu_plugin_id_t, qemu_plugin_tb* tb) {
    const size_t n = qemu_plugin_tb_n_insns(tb);
    qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &executed, n);
    if (n == 0) return;
    const char* sym = qemu_plugin_insn_symbol(qemu_plugin_tb_get_insn(tb, 0));
    // Only the block at the function's entry: a second block inside it (none today) would
    // otherwise snapshot twice per call.
    static uint64_t entry = 0;
    if (sym && std::strcmp(sym, kMark) == 0 && (entry == 0 || entry == qemu_plugin_tb_vaddr(tb))) {
        entry = qemu_plugin_tb_vaddr(tb);
        qemu_plugin_register_vcpu_tb_exec_cb(tb, on_mark, QEMU_PLUGIN_CB_NO_REGS, nullptr);
    }
}

void on_exit(qemu_plugin_id_t, void*) {
    char line[160];
    if (marks >= 2)
        std::snprintf(line, sizeof line, "insn_count: counted %" PRIu64 " instructions between the marks (%" PRIu64 " in all)\n",
                      snapshot[1] - snapshot[0], executed);
    else
        std::snprintf(line, sizeof line, "insn_count: %s called %d times, need 2 (%" PRIu64 " instructions in all)\n",
                      kMark, marks, executed);
    qemu_plugin_outs(line);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t*,
                                                                           int, char**) {
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, on_exit, nullptr);
    return 0;
}
