# tests/: CppUTest suites (run by ctest), purity checks on algo/, benchmarks and tools.
# Debian's CppUTestConfig.cmake points at a wrong include dir; its pkg-config file is right.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
find_package(Eigen3 REQUIRED NO_MODULE)

# easecam_add_test(NAME SOURCES... LIBS... [LABELS...] [DATA_DIR])
#   One CppUTest executable registered as one ctest test named NAME.
function(easecam_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
  target_link_libraries(${name} PRIVATE ${T_LIBS} PkgConfig::CPPUTEST)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    EASECAM_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
    EASECAM_BUILD_DIR="${CMAKE_BINARY_DIR}")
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
  SOURCES unit/test_fixed_point.cpp unit/test_config.cpp
  LIBS easecam_algo easecam_test_support
  LABELS unit algo)

# easecam_synth: renders a synthetic gesture to Y4M + truth JSON (tests/tools/).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(easecam_synth tools/easecam_synth.cpp)
target_link_libraries(easecam_synth PRIVATE easecam_test_support easecam_common CLI11::CLI11
                      nlohmann_json::nlohmann_json)
easecam_target_warnings(easecam_synth)

# The synthetic generator, its tool, and the Y4M reader/writer of common/.
easecam_add_test(support_unit_tests
  SOURCES unit/test_synth.cpp unit/test_synth_tool.cpp unit/test_y4m.cpp
  LIBS easecam_test_support easecam_common nlohmann_json::nlohmann_json
  LABELS unit)
target_compile_definitions(support_unit_tests PRIVATE EASECAM_SYNTH_TOOL="$<TARGET_FILE:easecam_synth>")
add_dependencies(support_unit_tests easecam_synth)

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
# --- firmware helper: take store, hal backends, easecamd (issue 3) ---
easecam_add_test(store_tests
  SOURCES firmware/test_take_store.cpp
  LIBS easecam_common easecam_test_support
  LABELS unit)
easecam_add_test(hal_tests
  SOURCES hal/test_v4l2.cpp hal/test_gpio.cpp hal/test_sim_backends.cpp hal/test_libcamera.cpp
  LIBS easecam_hal easecam_common easecam_test_support
  LABELS unit)
easecam_add_test(firmware_tests
  SOURCES firmware/test_config.cpp firmware/test_take_machine.cpp firmware/test_frame_path.cpp
  LIBS easecam_firmware easecam_test_support
  LABELS unit)
target_compile_definitions(firmware_tests PRIVATE EASECAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET easecam)
  easecam_add_test(sim_tests
    SOURCES sim/test_sim_e2e.cpp
    LIBS easecam_common easecam_test_support nlohmann_json::nlohmann_json
    LABELS sim)
  target_compile_definitions(sim_tests PRIVATE EASECAMD="$<TARGET_FILE:easecamd>" EASECAM="$<TARGET_FILE:easecam>")
  add_dependencies(sim_tests easecamd easecam)
endif()
# --- hardening (issue 7): fuzz regressions, faults, soak ---
# The fuzz targets of tests/fuzz/ replayed over their seed corpora and every past finding
# (tests/fuzz/regressions/<target>/), here with GCC and, in the asan preset, its sanitizers.
find_package(ZLIB REQUIRED)
file(GLOB EASECAM_FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
easecam_add_test(fuzz_regression_tests
  SOURCES fuzz/test_fuzz_regressions.cpp ${EASECAM_FUZZ_TARGET_SOURCES}
  LIBS easecam_host easecam_firmware easecam_hal easecam_common easecam_test_support ZLIB::ZLIB
  LABELS fuzz)
target_compile_definitions(fuzz_regression_tests PRIVATE EASECAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Fault tests (label faults): power cuts, full and failing storage, camera and button trouble, bad
# configuration. Slow: the default test preset leaves them out; `ctest --preset faults` runs them.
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

# Soak (label soak): >= 1000 takes in one accelerated run, with pulls and deletes; memory,
# descriptors and time per take must stay flat. `ctest --preset soak`.
easecam_add_test(soak_tests
  SOURCES soak/test_soak.cpp
  LIBS easecam_fault_support
  LABELS soak)
