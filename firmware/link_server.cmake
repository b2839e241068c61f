# The link's device side (docs/protocol.md): LinkServer + StoreCatalog. Included by firmware/CMakeLists.txt
# (easecamd links it) and by tests/CMakeLists.txt, whichever comes first.
if(NOT TARGET easecam_link_server)
  add_library(easecam_link_server STATIC
    ${CMAKE_CURRENT_LIST_DIR}/link_server.cpp ${CMAKE_CURRENT_LIST_DIR}/take_catalog.cpp)
  target_include_directories(easecam_link_server PUBLIC ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(easecam_link_server PUBLIC easecam_common)
  # the firmware version HELLO and INFO report
  target_compile_definitions(easecam_link_server PUBLIC EASECAM_LINK_VERSION="${PROJECT_VERSION}")
  easecam_target_warnings(easecam_link_server)
endif()
