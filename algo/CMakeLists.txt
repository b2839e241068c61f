# algo/: the portable core. Integer/fixed-point only, no heap, no OS calls, no exceptions.
# The checks in tests/purity/ hold it to that mechanically.
file(GLOB EASECAM_ALGO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(easecam_algo STATIC ${EASECAM_ALGO_SOURCES})
target_include_directories(easecam_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(easecam_algo PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics)
# The per-frame loops are integer filters and sums that GCC vectorises at -O3 (SSE2 here, NEON on
# the board): 1.5 times fewer instructions a frame than -O2 (docs/performance.md). Integer only,
# so the results are the same bit for bit. Debug (the sanitizer preset) keeps its -O0.
target_compile_options(easecam_algo PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
easecam_target_warnings(easecam_algo)
set_target_properties(easecam_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
