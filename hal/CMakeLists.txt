# hal/: interfaces to the world (camera, button, status LED, serial link, clock) and their
# backends. The simulation backends and V4L2 always build; libgpiod and libcamera backends build
# when their Debian package is found (libgpiod-dev, libcamera-dev), and configure says which
# were left out.
file(GLOB EASECAM_HAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM EASECAM_HAL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/libcamera_camera.cpp)
add_library(easecam_hal STATIC ${EASECAM_HAL_SOURCES})
target_include_directories(easecam_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(easecam_hal PUBLIC easecam_common easecam_algo)
easecam_target_warnings(easecam_hal)

find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD IMPORTED_TARGET libgpiod>=1.5)
if(GPIOD_FOUND)
  message(STATUS "easecam: GPIO backend (libgpiod ${GPIOD_VERSION}): built")
  target_link_libraries(easecam_hal PRIVATE PkgConfig::GPIOD)
  target_compile_definitions(easecam_hal PUBLIC EASECAM_HAVE_GPIOD=1)
else()
  message(STATUS "easecam: GPIO backend: NOT built (libgpiod-dev not found; scripts/install-deps.sh installs it)")
  target_compile_definitions(easecam_hal PUBLIC EASECAM_HAVE_GPIOD=0)
endif()

pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
if(LIBCAMERA_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/libcamera_camera.cpp)
  message(STATUS "easecam: libcamera backend (libcamera ${LIBCAMERA_VERSION}): built")
  target_sources(easecam_hal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/libcamera_camera.cpp)
  target_link_libraries(easecam_hal PRIVATE PkgConfig::LIBCAMERA)
  target_compile_definitions(easecam_hal PUBLIC EASECAM_HAVE_LIBCAMERA=1)
else()
  message(STATUS "easecam: libcamera backend: NOT built (libcamera-dev not found; scripts/install-deps.sh installs it)")
  target_compile_definitions(easecam_hal PUBLIC EASECAM_HAVE_LIBCAMERA=0)
endif()
