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

# The capacity: the largest frame an engine holds, which sizes every buffer of algo/ at compile
# time (algo/include/easecam/algo/capacity.h). PUBLIC, so the whole build agrees. A board build
# picks its camera size: -DEASECAM_CAPACITY=160x120 makes an engine of under 512 KiB.
set(EASECAM_CAPACITY "640x480" CACHE STRING "Largest frame the engine holds, WxH, both even")
if(NOT EASECAM_CAPACITY MATCHES "^([0-9]+)x([0-9]+)$")
  message(FATAL_ERROR "EASECAM_CAPACITY '${EASECAM_CAPACITY}': expected WxH, e.g. 320x240")
endif()
target_compile_definitions(easecam_algo PUBLIC EASECAM_MAX_WIDTH=${CMAKE_MATCH_1} EASECAM_MAX_HEIGHT=${CMAKE_MATCH_2})
