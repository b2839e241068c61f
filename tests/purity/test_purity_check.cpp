// scripts/check-algo-purity.sh is itself tested: it passes on algo/ as it is, fails on a float
// planted in the per-frame path, passes integer SIMD (arm_neon.h and Google Highway) and fails
// floating-point SIMD and conversions (docs/algorithm.md, "Purity"). Label purity.
#include <CppUTest/TestHarness.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/scratch_dir.h"
#include "support/subprocess.h"

using easecam::test::ProcessResult;
using easecam::test::run_process;
using easecam::test::ScratchDir;
using easecam::test::slurp;
using easecam::test::spit;

namespace {

const std::string kScript = std::string(EASECAM_SOURCE_DIR) + "/scripts/check-algo-purity.sh";

ProcessResult check(const std::vector<std::string>& args) {
    std::vector<std::string> argv{"/bin/bash", kScript};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_process(argv, 300);
}

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// Writes `source` to dir/name and runs the floating-point check on it alone.
ProcessResult check_unit(const ScratchDir& dir, const std::string& name, const std::string& source) {
    spit(dir / name, source);
    return check({"--fp-only", dir / name});
}

// Integer work the way a vectorised flow kernel does it: loads, 32-bit lane adds and multiplies,
// saturating doubling high multiply, widening, lane moves to and from general registers,
// broadcasts and zeroing (movi). algo/ itself has fmov d, x register moves today, and passes.
const char* kIntegerNeon = R"(#include <arm_neon.h>
#include <cstdint>
int32_t kernel(const int16_t* a, const int32_t* b, int32_t* out, int n) {
    int32x4_t acc = vdupq_n_s32(0);
    const int32x4_t k = vdupq_n_s32(3);
    for (int i = 0; i + 4 <= n; i += 4) {
        const int32x4_t x = vmovl_s16(vld1_s16(a + i));
        const int32x4_t y = vld1q_s32(b + i);
        acc = vaddq_s32(acc, vmulq_s32(x, k));
        acc = vqdmulhq_s32(acc, y);
        acc = vsetq_lane_s32(vgetq_lane_s32(y, 2), acc, 1);
        vst1q_s32(out + i, vshrq_n_s32(acc, 2));
    }
    return vgetq_lane_s32(acc, 3);
}
)";

const char* kFloatNeon = R"(#include <arm_neon.h>
void scale(const float* a, float* out, int n) {
    for (int i = 0; i + 4 <= n; i += 4) vst1q_f32(out + i, vmulq_f32(vld1q_f32(a + i), vld1q_f32(out + i)));
}
)";

// Highway 1.0 on GCC needs its target attributes on the caller: HWY_BEFORE_NAMESPACE does that.
const char* kIntegerHighway = R"(#include <cstdint>
#include <hwy/highway.h>
HWY_BEFORE_NAMESPACE();
namespace sample {
namespace hn = hwy::HWY_NAMESPACE;
void kernel(const int32_t* a, const int32_t* b, int32_t* out, int n) {
    const hn::ScalableTag<int32_t> d;
    const int lanes = static_cast<int>(hn::Lanes(d));
    for (int i = 0; i + lanes <= n; i += lanes) {
        const auto x = hn::LoadU(d, a + i), y = hn::LoadU(d, b + i);
        hn::StoreU(hn::Add(hn::Mul(x, y), hn::ShiftRight<3>(hn::Min(x, y))), d, out + i);
    }
}
}  // namespace sample
HWY_AFTER_NAMESPACE();
)";

const char* kFloatHighway = R"(#include <hwy/highway.h>
HWY_BEFORE_NAMESPACE();
namespace sample {
namespace hn = hwy::HWY_NAMESPACE;
void kernel(const float* a, float* out, int n) {
    const hn::ScalableTag<float> d;
    const int lanes = static_cast<int>(hn::Lanes(d));
    for (int i = 0; i + lanes <= n; i += lanes) hn::StoreU(hn::Max(hn::LoadU(d, a + i), hn::LoadU(d, out + i)), d, out + i);
}
}  // namespace sample
HWY_AFTER_NAMESPACE();
)";

// Scalar integer code whose conversion to float and back is the only floating point.
const char* kConversion = R"(#include <cstdint>
int32_t scaled(int32_t a) { return static_cast<int32_t>(static_cast<float>(a) * 0.7f); }
)";

// Bitfield moves (bfi, bfxil) share the bf prefix with the bfloat16 ops but are integer.
const char* kBitfield = R"(#include <cstdint>
uint64_t merge(uint64_t hi, uint64_t lo) { return (hi & ~0xffffffffull) | (lo & 0xffffffffull); }
uint32_t insert(uint32_t x, uint32_t f) { return (x & ~(0xffu << 8)) | ((f & 0xffu) << 8); }
)";

}  // namespace

TEST_GROUP(PurityCheck){};

TEST(PurityCheck, TheCurrentAlgoPassesBothChecks) {
    const ProcessResult r = check({EASECAM_BUILD_DIR});
    CHECK_EQUAL_TEXT(0, r.exit_code, (r.out + r.err).c_str());
    CHECK(has(r.out, "no allocator, OS or libm symbol"));
    CHECK(has(r.out, "hold no floating-point instruction"));
}

TEST(PurityCheck, AFloatPlantedInThePerFramePathFails) {
    ScratchDir dir("purity");
    const std::filesystem::path copy = dir / "algo";
    std::filesystem::copy(std::string(EASECAM_SOURCE_DIR) + "/algo", copy, std::filesystem::copy_options::recursive);
    const std::string engine = (copy / "src/engine.cpp").string();
    std::string text = slurp(engine);
    const std::size_t push = text.find("SpeedEngine::push(");
    CHECK_TEXT(push != std::string::npos, "algo/src/engine.cpp defines no SpeedEngine::push( to plant in");
    const std::size_t body = text.find('{', push);
    CHECK(body != std::string::npos);
    text.insert(body + 1, "\n    volatile float x = 1.5f; x *= 3.0f;\n");
    spit(engine, text);

    const ProcessResult r = check({"--fp-only", "--algo-dir", copy.string()});
    CHECK_EQUAL_TEXT(1, r.exit_code, (r.out + r.err).c_str());
    CHECK_TEXT(has(r.err, "SpeedEngine::push") && has(r.err, "fmul"), r.err.c_str());
    CHECK_TEXT(has(r.err, "engine.cpp"), r.err.c_str());
}

TEST(PurityCheck, IntegerNeonPasses) {
    ScratchDir dir("purity");
    const ProcessResult r = check_unit(dir, "integer_neon.cpp", kIntegerNeon);
    CHECK_EQUAL_TEXT(0, r.exit_code, (r.out + r.err).c_str());
}

TEST(PurityCheck, IntegerHighwayPasses) {
    ScratchDir dir("purity");
    const ProcessResult r = check_unit(dir, "integer_highway.cpp", kIntegerHighway);
    CHECK_EQUAL_TEXT(0, r.exit_code, (r.out + r.err).c_str());
}

TEST(PurityCheck, BitfieldMovesPass) {
    ScratchDir dir("purity");
    const ProcessResult r = check_unit(dir, "bitfield.cpp", kBitfield);
    CHECK_EQUAL_TEXT(0, r.exit_code, (r.out + r.err).c_str());
}

TEST(PurityCheck, FloatNeonFails) {
    ScratchDir dir("purity");
    const ProcessResult r = check_unit(dir, "float_neon.cpp", kFloatNeon);
    CHECK_EQUAL_TEXT(1, r.exit_code, (r.out + r.err).c_str());
    CHECK_TEXT(has(r.err, "fmul") && has(r.err, "scale("), r.err.c_str());
}

TEST(PurityCheck, FloatHighwayFails) {
    ScratchDir dir("purity");
    const ProcessResult r = check_unit(dir, "float_highway.cpp", kFloatHighway);
    CHECK_EQUAL_TEXT(1, r.exit_code, (r.out + r.err).c_str());
    CHECK_TEXT(has(r.err, "fmax"), r.err.c_str());
}

TEST(PurityCheck, ConversionsToAndFromFloatFail) {
    ScratchDir dir("purity");
    const ProcessResult r = check_unit(dir, "conversion.cpp", kConversion);
    CHECK_EQUAL_TEXT(1, r.exit_code, (r.out + r.err).c_str());
    CHECK_TEXT(has(r.err, "scvtf") && has(r.err, "fcvtzs"), r.err.c_str());
}

TEST(PurityCheck, AnAllocatorCallInTheArchiveFails) {
    // A stand-in build folder whose libeasecam_algo.a calls malloc: the symbol check (run
    // first) must name it.
    ScratchDir dir("purity");
    std::filesystem::create_directories(dir / "build/algo");
    spit(dir / "heap.cpp", "#include <cstdlib>\nvoid* grab(unsigned long n) { return std::malloc(n); }\n");
    const ProcessResult cc = run_process({"/usr/bin/c++", "-O2", "-c", dir / "heap.cpp", "-o", dir / "heap.o"});
    CHECK_EQUAL_TEXT(0, cc.exit_code, cc.err.c_str());
    const ProcessResult ar = run_process({"/usr/bin/ar", "rcs", dir / "build/algo/libeasecam_algo.a", dir / "heap.o"});
    CHECK_EQUAL_TEXT(0, ar.exit_code, ar.err.c_str());

    const ProcessResult r = check({dir / "build"});
    CHECK_EQUAL_TEXT(1, r.exit_code, (r.out + r.err).c_str());
    CHECK_TEXT(has(r.err, "malloc"), r.err.c_str());
}
