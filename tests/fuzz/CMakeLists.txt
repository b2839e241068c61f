# tests/fuzz/: libFuzzer targets, built by the `fuzz` preset (clang, ASan + UBSan, libFuzzer);
# scripts/fuzz.sh runs them. In the normal build the same target sources are replayed over the
# seed corpora and past findings by fuzz_regression_tests (tests/CMakeLists.txt).
find_package(ZLIB REQUIRED)
file(GLOB EASECAM_FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_library(easecam_fuzz_targets STATIC ${EASECAM_FUZZ_TARGET_SOURCES})
target_link_libraries(easecam_fuzz_targets PUBLIC easecam_host easecam_firmware easecam_hal easecam_common ZLIB::ZLIB)
easecam_target_warnings(easecam_fuzz_targets)

set(EASECAM_FUZZ_TARGETS y4m_reader take_analysis take_manifest config_file button_script host_take
                         link_frames device_requests host_responses)
foreach(t ${EASECAM_FUZZ_TARGETS})
  add_executable(fuzz_${t} libfuzzer_main.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE EASECAM_FUZZ_ENTRY=${t})
  target_link_libraries(fuzz_${t} PRIVATE easecam_fuzz_targets)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  easecam_target_warnings(fuzz_${t})
endforeach()
# `easecam_fuzz`: the targets alone (scripts/fuzz.sh builds only these, not the programs).
list(TRANSFORM EASECAM_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE _fuzz_executables)
add_custom_target(easecam_fuzz DEPENDS ${_fuzz_executables})
# scripts/fuzz.sh reads the list from here.
string(REPLACE ";" "\n" _targets "${EASECAM_FUZZ_TARGETS}")
file(WRITE ${CMAKE_BINARY_DIR}/fuzz-targets.txt "${_targets}\n")
