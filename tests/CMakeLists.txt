# tests/: CppUTest suites (run by ctest), purity checks on algo/, benchmarks and tools.
# Debian's CppUTestConfig.cmake points at a wrong include dir; its pkg-config file is right.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
find_package(Eigen3 REQUIRED NO_MODULE)

# EASECAM_TEST_LAUNCHER: the prefix a test puts before a built program it runs through a shell
# (std::system, popen): empty natively, "qemu-aarch64 -L / " in the aarch64 cross-build, where
# the kernel cannot exec an aarch64 binary by itself (no binfmt_misc in CI).
# EASECAM_TEST_TIME_SCALE: what a test that races a deadline or a kill against real work
# multiplies its wall-clock windows by: 1 natively, 10 under qemu-user (measured ~9x slower).
set(EASECAM_TEST_LAUNCHER "")
set(EASECAM_TEST_TIME_SCALE 1)
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " EASECAM_TEST_LAUNCHER)
  string(APPEND EASECAM_TEST_LAUNCHER " ")
  set(EASECAM_TEST_TIME_SCALE 10)
endif()

# easecam_add_test(NAME SOURCES... LIBS... [LABELS...] [DATA_DIR])
#   One CppUTest executable registered as one ctest test named NAME.
function(easecam_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  # A build without some part (e.g. the aarch64 preset builds no host tool) leaves out the
  # tests that need it, and says so.
  foreach(lib IN LISTS T_LIBS)
    if(lib MATCHES "^easecam_" AND NOT TARGET ${lib})
      message(STATUS "easecam: test ${name} not built: ${lib} is not part of this build")
      return()
    endif()
  endforeach()
  add_executable(${name} ${T_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
  target_link_libraries(${name} PRIVATE ${T_LIBS} PkgConfig::CPPUTEST)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    EASECAM_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
    EASECAM_BUILD_DIR="${CMAKE_BINARY_DIR}"
    EASECAM_TEST_LAUNCHER="${EASECAM_TEST_LAUNCHER}"
    EASECAM_TEST_TIME_SCALE=${EASECAM_TEST_TIME_SCALE})
  easecam_target_warnings(${name})
  add_test(NAME ${name} COMMAND ${name} -c)
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

file(GLOB EASECAM_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
list(REMOVE_ITEM EASECAM_TEST_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
add_library(easecam_test_support STATIC ${EASECAM_TEST_SUPPORT} ${CMAKE_CURRENT_SOURCE_DIR}/support/anchor.cpp)
target_include_directories(easecam_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(easecam_test_support PUBLIC easecam_algo easecam_common)
easecam_target_warnings(easecam_test_support)

easecam_add_test(algo_unit_tests
  SOURCES algo/test_fixed_point.cpp algo/test_config.cpp algo/test_solver_reference.cpp algo/test_timing.cpp
          algo/test_patch_flow.cpp
  LIBS easecam_algo easecam_test_support Eigen3::Eigen
  LABELS unit algo)

easecam_add_test(algo_accuracy_tests
  SOURCES algo/test_speed_accuracy.cpp
  LIBS easecam_algo easecam_common easecam_test_support
  LABELS accuracy algo)

# Counts every malloc/operator new from engine set-up to teardown (algo/test_no_heap.cpp).
easecam_add_test(algo_heap_tests
  SOURCES algo/test_no_heap.cpp algo/test_bands.cpp
  LIBS easecam_algo easecam_common easecam_test_support
  LABELS unit algo)

# The engine's footprint per capacity (tests/footprint/): one executable per capacity, headers
# only, each compiled as a board build of that capacity would be.
foreach(capacity 160x120 320x240 640x480)
  string(REPLACE "x" ";" wh ${capacity})
  list(GET wh 0 cap_w)
  list(GET wh 1 cap_h)
  easecam_add_test(footprint_tests_${capacity}
    SOURCES footprint/test_footprint.cpp
    LABELS unit algo)
  target_include_directories(footprint_tests_${capacity} PRIVATE ${PROJECT_SOURCE_DIR}/algo/include)
  target_compile_definitions(footprint_tests_${capacity} PRIVATE EASECAM_MAX_WIDTH=${cap_w} EASECAM_MAX_HEIGHT=${cap_h})
endforeach()

# scripts/check-algo-purity.sh held to its word (label purity): it passes on algo/ as it is and
# fails on a float planted in SpeedEngine::push; integer NEON and Highway pass, float SIMD fails.
# Native, unsanitized builds only: the script checks the sources (compiled for aarch64 by
# itself) and this build's libeasecam_algo.a, whose symbols a sanitizer would add to.
if(NOT CMAKE_CROSSCOMPILING AND NOT EASECAM_SANITIZE)
  easecam_add_test(purity_check_tests
    SOURCES purity/test_purity_check.cpp
    LIBS easecam_algo easecam_test_support
    LABELS purity)
  target_compile_definitions(purity_check_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_tests_properties(purity_check_tests PROPERTIES TIMEOUT 600)
endif()

# The layout rules (docs/coding-style.md) over every tracked C++ file, and the checker held to
# its word on files that break each rule (label style).
add_test(NAME style_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-style.sh)
add_test(NAME style_check_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/style/test_check_style.sh)
set_tests_properties(style_check style_check_rules PROPERTIES LABELS style)

# easecam_synth: renders a synthetic gesture to Y4M + truth JSON (tests/tools/).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(easecam_synth tools/easecam_synth.cpp)
target_link_libraries(easecam_synth PRIVATE easecam_test_support easecam_common CLI11::CLI11
                      nlohmann_json::nlohmann_json)
easecam_target_warnings(easecam_synth)

# The synthetic generator, its tool (tests/tools/), and the Y4M reader/writer of common/.
easecam_add_test(support_unit_tests
  SOURCES tools/test_synth.cpp tools/test_synth_tool.cpp common/test_y4m.cpp
  LIBS easecam_test_support easecam_common nlohmann_json::nlohmann_json
  LABELS unit)
target_compile_definitions(support_unit_tests PRIVATE EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
add_dependencies(support_unit_tests easecam_synth)

# --- the take store, hal backends, easecamd ---
easecam_add_test(store_tests
  SOURCES common/test_take_store.cpp
  LIBS easecam_common easecam_test_support
  LABELS unit)
easecam_add_test(hal_tests
  SOURCES hal/test_v4l2.cpp hal/test_gpio.cpp hal/test_sim_backends.cpp hal/test_libcamera.cpp
  LIBS easecam_hal easecam_common easecam_test_support
  LABELS unit)
easecam_add_test(firmware_tests
  SOURCES firmware/test_config.cpp firmware/test_take_machine.cpp firmware/test_frame_path.cpp
          firmware/test_button_latency.cpp
  LIBS easecam_firmware easecam_test_support
  LABELS unit)
target_compile_definitions(firmware_tests PRIVATE EASECAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Protocol (docs/protocol.md): the shared codec against tests/protocol/vectors.txt.
add_library(easecam_protocol_samples STATIC protocol/samples.cpp)
target_include_directories(easecam_protocol_samples PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(easecam_protocol_samples PUBLIC easecam_common)
target_compile_definitions(easecam_protocol_samples PRIVATE EASECAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
easecam_target_warnings(easecam_protocol_samples)
add_executable(easecam_protocol_vectors protocol/print_vectors.cpp)
target_link_libraries(easecam_protocol_vectors PRIVATE easecam_protocol_samples)
easecam_target_warnings(easecam_protocol_vectors)
easecam_add_test(protocol_unit_tests
  SOURCES protocol/test_codec.cpp protocol/test_messages.cpp
  LIBS easecam_protocol_samples easecam_common
  LABELS unit protocol)
target_compile_definitions(protocol_unit_tests PRIVATE EASECAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
easecam_add_test(protocol_device_tests
  SOURCES protocol/test_link_server.cpp protocol/fake_device.cpp
  LIBS easecam_link_server easecam_protocol_samples easecam_common
  LABELS unit protocol)
easecam_add_test(protocol_host_tests
  SOURCES protocol/test_host_link.cpp protocol/fake_device.cpp protocol/memory_link.cpp protocol/byte_faults.cpp
          protocol/take_fixture.cpp
  LIBS easecam_host easecam_link_server easecam_protocol_samples easecam_test_support easecam_common
  LABELS unit protocol)
add_executable(easecam_fault_relay protocol/fault_relay.cpp protocol/byte_faults.cpp)
target_include_directories(easecam_fault_relay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(easecam_fault_relay PRIVATE easecam_hal easecam_common CLI11::CLI11)
easecam_target_warnings(easecam_fault_relay)
# The real easecamd and easecam over pseudo-terminals, directly and through the fault relay.
if(TARGET easecam)  # not in the aarch64 build (no host tool)
easecam_add_test(protocol_sim_tests
  SOURCES protocol/test_link_sim.cpp protocol/test_watch_realtime.cpp protocol/test_live_picture_sim.cpp
          protocol/process.cpp
  LIBS easecam_host easecam_test_support easecam_common nlohmann_json::nlohmann_json
  LABELS sim protocol)
target_compile_definitions(protocol_sim_tests PRIVATE
  EASECAM_HOST_TOOL="$<TARGET_FILE:easecam>" EASECAM_DAEMON="$<TARGET_FILE:easecamd>"
  EASECAM_RELAY_TOOL="$<TARGET_FILE:easecam_fault_relay>" EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
add_dependencies(protocol_sim_tests easecam easecamd easecam_fault_relay easecam_synth)
if(EASECAM_SANITIZE)
  target_compile_definitions(protocol_sim_tests PRIVATE EASECAM_SANITIZED=1)
endif()
endif()

# The host tool's tests; the aarch64 cross-build (preset aarch64) builds no host tool.
if(TARGET easecam_host)
easecam_add_test(host_curve_tests
  SOURCES host/test_curve.cpp
  LIBS easecam_host
  LABELS unit host)
target_compile_definitions(host_curve_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

easecam_add_test(host_cli_tests
  SOURCES host/test_cli.cpp
  LIBS easecam_host
  LABELS host cli)
target_compile_definitions(host_cli_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EASECAM_BINARY="$<TARGET_FILE:easecam>"
                           EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
add_dependencies(host_cli_tests easecam easecam_synth)

# `easecam serve`'s routes through a real HTTP client on a scratch library, and `easecam cut`
# and `rm --local`, the command-line twins of the page's re-cut and delete.
easecam_add_test(host_serve_tests
  SOURCES host/test_serve.cpp protocol/take_fixture.cpp protocol/process.cpp
  LIBS easecam_host easecam_test_support
  LABELS host serve)
target_compile_definitions(host_serve_tests PRIVATE EASECAM_BINARY="$<TARGET_FILE:easecam>"
  EASECAM_DAEMON="$<TARGET_FILE:easecamd>" EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
add_dependencies(host_serve_tests easecam easecamd easecam_synth)

# `easecam extract` on clips Debian's ffmpeg encodes (MP4, MOV, MKV) and on bad videos.
easecam_add_test(host_video_tests
  SOURCES host/test_extract_video.cpp protocol/process.cpp
  LIBS easecam_test_support nlohmann_json::nlohmann_json
  LABELS host video)
target_compile_definitions(host_video_tests PRIVATE EASECAM_BINARY="$<TARGET_FILE:easecam>"
                           EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
add_dependencies(host_video_tests easecam easecam_synth)
# The shell completion the host package installs (docs/packaging.md).
if(TARGET easecam_package_files AND NOT CMAKE_CROSSCOMPILING)
  easecam_add_test(host_completion_tests
    SOURCES host/test_completion.cpp
    LIBS easecam_test_support
    LABELS host cli package)
  target_compile_definitions(host_completion_tests PRIVATE EASECAM_BINARY="$<TARGET_FILE:easecam>"
                             EASECAM_COMPLETION_DIR="$<TARGET_FILE_DIR:easecam>/package")
  add_dependencies(host_completion_tests easecam easecam_package_files)
endif()

easecam_add_test(export_golden_tests
  SOURCES interop/test_golden.cpp
  LIBS easecam_host
  LABELS unit host golden)
target_compile_definitions(export_golden_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Readers nobody here wrote (glTF-Validator, Blender, assimp); each skips loudly when absent.
easecam_add_test(export_reader_tests
  SOURCES interop/test_readers.cpp
  LIBS easecam_host
  LABELS interop host)
target_compile_definitions(export_reader_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The Blender add-on (host_tool/blender/) installed from its zip and run in headless Blender,
# compared with `easecam apply`; skips loudly without Blender.
easecam_add_test(blender_addon_tests
  SOURCES interop/test_blender_addon.cpp
  LIBS easecam_test_support nlohmann_json::nlohmann_json
  LABELS interop host)
target_compile_definitions(blender_addon_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EASECAM_BINARY="$<TARGET_FILE:easecam>"
                           EASECAM_BLENDER_ADDON_ZIP="$<TARGET_PROPERTY:easecam_blender_addon,EASECAM_ZIP>")
add_dependencies(blender_addon_tests easecam easecam_blender_addon)
if(TARGET easecamd)  # the simulated appliance, for "newest take from the appliance"
  target_compile_definitions(blender_addon_tests PRIVATE EASECAM_DAEMON="$<TARGET_FILE:easecamd>")
  add_dependencies(blender_addon_tests easecamd)
endif()
# `easecam serve`'s page in headless Chromium: the demo's take recorded by the simulated
# appliance, browsed, re-cut by a drag, exported; skips loudly without Chromium.
if(TARGET easecamd)
  easecam_add_test(serve_page_tests
    SOURCES interop/test_serve_page.cpp
    LIBS easecam_host easecam_test_support
    LABELS interop host serve)
  target_compile_definitions(serve_page_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             EASECAM_BINARY="$<TARGET_FILE:easecam>" EASECAM_DAEMON="$<TARGET_FILE:easecamd>"
                             EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
  add_dependencies(serve_page_tests easecam easecamd easecam_synth)
endif()
endif()  # TARGET easecam_host
if(TARGET easecam)
  easecam_add_test(sim_tests
    SOURCES sim/test_sim_e2e.cpp
    LIBS easecam_common easecam_test_support nlohmann_json::nlohmann_json
    LABELS sim)
  target_compile_definitions(sim_tests PRIVATE EASECAMD="$<TARGET_FILE:easecamd>" EASECAM="$<TARGET_FILE:easecam>")
  add_dependencies(sim_tests easecamd easecam)
endif()
# Hostile tests (label hostile, in the default suite): the real programs as a careless or
# hostile user drives them, one case per defect found that way (tests/hostile/).
if(TARGET easecam)
  easecam_add_test(hostile_tests
    SOURCES hostile/test_hostile_library.cpp hostile/test_hostile_device.cpp
            hostile/test_hostile_outputs.cpp hostile/test_hostile_inputs.cpp
            hostile/test_hostile_numbers.cpp hostile/test_hostile_pull.cpp hostile/hostile_support.cpp
            protocol/process.cpp
    LIBS easecam_common easecam_test_support nlohmann_json::nlohmann_json
    LABELS hostile)
  target_compile_definitions(hostile_tests PRIVATE
    EASECAM_HOST_TOOL="$<TARGET_FILE:easecam>" EASECAM_DAEMON="$<TARGET_FILE:easecamd>"
    EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
  add_dependencies(hostile_tests easecam easecamd easecam_synth)
  if(EASECAM_SANITIZE)
    target_compile_definitions(hostile_tests PRIVATE EASECAM_SANITIZED=1)
  endif()
endif()

# --- hardening (docs/reliability.md): fuzz regressions, faults, soak ---
# The fuzz targets of tests/fuzz/ replayed over their seed corpora and every past finding
# (tests/fuzz/regressions/<target>/), here with GCC and, in the asan preset, its sanitizers.
if(TARGET easecam_host)  # the aarch64 cross-build has no host tool
find_package(ZLIB REQUIRED)
file(GLOB EASECAM_FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
easecam_add_test(fuzz_regression_tests
  SOURCES fuzz/test_fuzz_regressions.cpp ${EASECAM_FUZZ_TARGET_SOURCES}
  LIBS easecam_host easecam_firmware easecam_hal easecam_common easecam_test_support ZLIB::ZLIB
  LABELS fuzz)
target_compile_definitions(fuzz_regression_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# The link's security points (docs/threat-model.md) against easecamd's real link handler: fast, in the default suite.
easecam_add_test(security_tests
  SOURCES security/test_link_security.cpp fuzz/fuzz_device.cpp fuzz/fuzz_support.cpp protocol/fake_device.cpp
          protocol/memory_link.cpp protocol/byte_faults.cpp
  LIBS easecam_firmware easecam_host easecam_link_server easecam_protocol_samples easecam_common easecam_test_support
  LABELS unit security)

# Fault tests (label faults): power cuts, full and failing storage, camera and button trouble, bad
# configuration. Slow: the default test preset leaves them out; `ctest --preset faults` runs them.
# Native only: under qemu-user they would take an hour.
if(TARGET easecamd AND NOT CMAKE_CROSSCOMPILING)
add_library(easecam_fault_support STATIC faults/fault_support.cpp)
target_link_libraries(easecam_fault_support PUBLIC easecam_firmware easecam_test_support)
target_include_directories(easecam_fault_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
easecam_target_warnings(easecam_fault_support)
easecam_add_test(power_cut_tests
  SOURCES faults/test_power_cuts.cpp
  LIBS easecam_fault_support
  LABELS faults)
easecam_add_test(fault_tests
  SOURCES faults/test_storage_faults.cpp faults/test_camera_faults.cpp faults/test_button_faults.cpp
          faults/test_config_faults.cpp
  LIBS easecam_fault_support
  LABELS faults)
target_compile_definitions(power_cut_tests PRIVATE EASECAMD="$<TARGET_FILE:easecamd>")
target_compile_definitions(fault_tests PRIVATE EASECAMD="$<TARGET_FILE:easecamd>")
add_dependencies(power_cut_tests easecamd)
add_dependencies(fault_tests easecamd)
# Link trouble against the in-process daemon while it records (needs the host tool's client).
easecam_add_test(link_fault_tests
  SOURCES faults/test_link_faults.cpp protocol/process.cpp
  LIBS easecam_fault_support easecam_host
  LABELS faults)
target_compile_definitions(link_fault_tests PRIVATE EASECAM_HOST_TOOL="$<TARGET_FILE:easecam>")
add_dependencies(link_fault_tests easecam)

# Soak (label soak): >= 1000 takes in one accelerated run, with pulls and deletes over the
# protocol; memory, descriptors and CPU time per take must stay flat. `ctest --preset soak`.
easecam_add_test(soak_tests
  SOURCES soak/test_soak.cpp protocol/memory_link.cpp protocol/byte_faults.cpp
  LIBS easecam_fault_support easecam_host easecam_link_server
  LABELS soak)
endif()

# The kernel-in-the-loop tier (tests/kernel/run-kil.sh): Debian's stock kernel under
# qemu-system-x86_64 runs the gadget script, easecamd (vivid camera, CP2112 button) and easecam.
# Label kernel, kept out of the default test preset: `ctest --preset kernel`.
if(TARGET easecamd AND TARGET easecam AND NOT CMAKE_CROSSCOMPILING AND NOT EASECAM_SANITIZE)
  # Its host half: judges the pulled take against the recording fed through vivid.
  add_executable(easecam_kil_check kernel/kil_check.cpp)
  target_link_libraries(easecam_kil_check PRIVATE easecam_common CLI11::CLI11 nlohmann_json::nlohmann_json)
  easecam_target_warnings(easecam_kil_check)
  add_test(NAME kernel_in_the_loop
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kernel/run-kil.sh --build ${CMAKE_BINARY_DIR})
  set_tests_properties(kernel_in_the_loop PROPERTIES LABELS kernel TIMEOUT 900 RUN_SERIAL TRUE)
endif()

# --- easecam_bench and the evaluation (docs/performance.md, docs/evaluation.md) ---
include(${CMAKE_CURRENT_SOURCE_DIR}/eval/eval.cmake)

# A test that could not do all of its work (no ../shared/data, no Blender, no kernel tools ...)
# prints "SKIPPED: why": ctest then reports it as skipped, not as passed, and scripts/test.sh
# lists the reasons. Set last, so it covers every test of this folder.
get_property(easecam_all_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${easecam_all_tests} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
