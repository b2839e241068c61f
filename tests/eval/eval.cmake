# Benchmark and evaluation (docs/performance.md, docs/evaluation.md), included from tests/CMakeLists.txt.
# OpenCV is optional: without it the peers are skipped with a message.
find_package(OpenCV QUIET COMPONENTS core imgproc video imgcodecs)
find_package(fmt REQUIRED)

add_library(easecam_eval_support STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/dense_flow.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/peer_flow.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/machine.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/speed_runs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/media_cache.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/flow_eval.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/pendulum_eval.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/eval/synthetic_eval.cpp)
target_include_directories(easecam_eval_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(easecam_eval_support PUBLIC easecam_algo easecam_common easecam_test_support fmt::fmt)
target_compile_definitions(easecam_eval_support PRIVATE EASECAM_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
if(OpenCV_FOUND)
  message(STATUS "easecam: OpenCV ${OpenCV_VERSION} found: the benchmark and evaluation measure its flows")
  target_compile_definitions(easecam_eval_support PRIVATE EASECAM_HAVE_OPENCV=1)
  target_include_directories(easecam_eval_support SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(easecam_eval_support PRIVATE ${OpenCV_LIBS})
else()
  message(STATUS "easecam: OpenCV not found: benchmark and evaluation run without peers")
endif()
easecam_target_warnings(easecam_eval_support)

# easecam_bench: a program, not a test (scripts/bench.sh).
add_executable(easecam_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/easecam_bench.cpp)
target_link_libraries(easecam_bench PRIVATE easecam_eval_support easecam_test_support CLI11::CLI11)
easecam_target_warnings(easecam_bench)

# easecam_count: the bench's per-frame work with its steady-state frames marked for callgrind or
# the qemu plugin (scripts/count-instructions.sh). A program; its ctest only checks that it runs.
add_executable(easecam_count ${CMAKE_CURRENT_SOURCE_DIR}/bench/easecam_count.cpp)
target_link_libraries(easecam_count PRIVATE easecam_eval_support easecam_test_support CLI11::CLI11)
easecam_target_warnings(easecam_count)
add_test(NAME easecam_count_smoke COMMAND easecam_count --size 160x120 --frames 2)
set_tests_properties(easecam_count_smoke PROPERTIES LABELS bench
                     PASS_REGULAR_EXPRESSION "counted: 2 frames, method window, flow default, 160x120")

# easecam_eval: regenerates docs/evaluation.md (scripts/evaluate.sh). Its charts go through the
# host tool's plotting code, so it needs the host library.
if(TARGET easecam_host)
  add_executable(easecam_eval ${CMAKE_CURRENT_SOURCE_DIR}/eval/easecam_eval.cpp ${CMAKE_CURRENT_SOURCE_DIR}/eval/figures.cpp)
  target_link_libraries(easecam_eval PRIVATE easecam_eval_support easecam_host CLI11::CLI11)
  target_compile_definitions(easecam_eval PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             EASECAM_BUILD_DIR="${CMAKE_BINARY_DIR}")
  easecam_target_warnings(easecam_eval)
endif()

# The fast subset of the evaluation as a ctest (label eval): Yosemite, two pendulum half swings,
# a rendered gesture. Needs ffmpeg and ../shared/data for the first two (skips loudly without).
easecam_add_test(eval_subset_tests
  SOURCES eval/test_eval_subset.cpp
  LIBS easecam_eval_support easecam_test_support
  LABELS eval)
target_compile_definitions(eval_subset_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(EASECAM_SANITIZE)
  target_compile_definitions(eval_subset_tests PRIVATE EASECAM_SANITIZED=1)
endif()
