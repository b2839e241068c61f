# common/: formats and types shared by firmware, hal and host_tool (never by algo): the result
# type, the Y4M reader/writer, the take store's on-disk format, the engine's worker threads.
file(GLOB EASECAM_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(easecam_common STATIC ${EASECAM_COMMON_SOURCES})
target_include_directories(easecam_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)  # crc32 (common/crc32.h)
find_package(Threads REQUIRED)  # band_workers.h
target_link_libraries(easecam_common PUBLIC easecam_algo nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE ZLIB::ZLIB)
easecam_target_warnings(easecam_common)
