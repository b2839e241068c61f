# firmware/: easecamd. Everything but main() is a library so the tests drive the daemon, the
# state machine and the configuration parser in-process.
find_package(PkgConfig REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

# The link's device side (docs/protocol.md): LinkServer + StoreCatalog, a library of its own so
# the protocol tests drive it without the daemon.
set(EASECAM_LINK_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/link_server.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/src/take_catalog.cpp)
add_library(easecam_link_server STATIC ${EASECAM_LINK_SERVER_SOURCES})
target_include_directories(easecam_link_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(easecam_link_server PUBLIC easecam_common)
# the firmware version HELLO and INFO report
target_compile_definitions(easecam_link_server PUBLIC EASECAM_LINK_VERSION="${PROJECT_VERSION}")
easecam_target_warnings(easecam_link_server)

file(GLOB EASECAM_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM EASECAM_FIRMWARE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp ${EASECAM_LINK_SERVER_SOURCES})
add_library(easecam_firmware STATIC ${EASECAM_FIRMWARE_SOURCES})
target_include_directories(easecam_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(easecam_firmware PUBLIC easecam_hal easecam_common easecam_algo easecam_link_server nlohmann_json::nlohmann_json
                      Threads::Threads PRIVATE PkgConfig::INIH)
easecam_target_warnings(easecam_firmware)

pkg_check_modules(SYSTEMD IMPORTED_TARGET libsystemd)
if(SYSTEMD_FOUND)
  message(STATUS "easecam: systemd readiness and watchdog (libsystemd ${SYSTEMD_VERSION}): built")
  target_link_libraries(easecam_firmware PRIVATE PkgConfig::SYSTEMD)
  target_compile_definitions(easecam_firmware PRIVATE EASECAM_HAVE_SYSTEMD=1)
else()
  message(STATUS "easecam: systemd notification: NOT built (libsystemd-dev not found; scripts/install-deps.sh installs it)")
  target_compile_definitions(easecam_firmware PRIVATE EASECAM_HAVE_SYSTEMD=0)
endif()

add_executable(easecamd src/main.cpp)
target_link_libraries(easecamd PRIVATE easecam_firmware CLI11::CLI11)
target_compile_definitions(easecamd PRIVATE EASECAM_VERSION="${PROJECT_VERSION}")
easecam_target_warnings(easecamd)
install(TARGETS easecamd RUNTIME DESTINATION bin)
