# host_tool/: the operator's program `easecam`. The commands live in a library so the tests can
# call them in-process; main.cpp only wires CLI11 to them.
# Everything installed from here is the host package's (component host; board/CMakeLists.txt).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME host)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-png)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
# `easecam extract` decodes MP4/MOV/MKV through Debian's FFmpeg libraries (video_decoder.cpp).
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
# `easecam serve` (docs/web.md): Debian's cpp-httplib, built as a library with OpenSSL, zlib
# and brotli; its pkg-config flags must be used so the header's classes match the library's.
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
if(NOT HTTPLIB_FOUND)
  message(FATAL_ERROR "easecam serve needs cpp-httplib: apt-get install libcpp-httplib-dev "
                      "(scripts/install-deps.sh installs it)")
endif()

file(GLOB EASECAM_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM EASECAM_HOST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
# The web page's files, compiled in as byte arrays (no build step for the page, no CDN).
set(EASECAM_WEB_FILES index.html app.js style.css)
set(EASECAM_WEB_SOURCES ${EASECAM_WEB_FILES})
list(TRANSFORM EASECAM_WEB_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/)
set(EASECAM_WEB_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(OUTPUT ${EASECAM_WEB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${EASECAM_WEB_ASSETS_CPP} -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/web
          "-DFILES=${EASECAM_WEB_FILES}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedWebAssets.cmake
  DEPENDS ${EASECAM_WEB_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/EmbedWebAssets.cmake
  COMMENT "Embedding the web page (host_tool/web/) into web_assets.cpp"
  VERBATIM)
add_library(easecam_host STATIC ${EASECAM_HOST_SOURCES} ${EASECAM_WEB_ASSETS_CPP} ${CMAKE_CURRENT_SOURCE_DIR}/src/commands.h)
target_include_directories(easecam_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(easecam_host PUBLIC easecam_common easecam_algo CLI11::CLI11
                      nlohmann_json::nlohmann_json Eigen3::Eigen fmt::fmt
                      TinyGLTF::TinyGLTF PkgConfig::CAIRO PkgConfig::LIBSERIALPORT PkgConfig::FFMPEG
                      PkgConfig::HTTPLIB)
easecam_target_warnings(easecam_host)

add_executable(easecam src/main.cpp)
target_link_libraries(easecam PRIVATE easecam_host)
easecam_target_warnings(easecam)
target_compile_definitions(easecam PRIVATE EASECAM_VERSION="${PROJECT_VERSION}")
install(TARGETS easecam RUNTIME DESTINATION bin)

# The Blender add-on (host_tool/blender/): zipped as Blender's "Install add-on" takes it, one
# package folder at the top of the archive.
file(GLOB EASECAM_BLENDER_ADDON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/blender/easecam_timing/*.py)
set(EASECAM_BLENDER_ADDON_ZIP ${CMAKE_BINARY_DIR}/easecam_blender_addon.zip)
set(EASECAM_BLENDER_ADDON_FILES)
foreach(source IN LISTS EASECAM_BLENDER_ADDON_SOURCES)
  get_filename_component(name ${source} NAME)
  list(APPEND EASECAM_BLENDER_ADDON_FILES easecam_timing/${name})
endforeach()
add_custom_command(OUTPUT ${EASECAM_BLENDER_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${EASECAM_BLENDER_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E tar cf ${EASECAM_BLENDER_ADDON_ZIP} --format=zip -- ${EASECAM_BLENDER_ADDON_FILES}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/blender
  DEPENDS ${EASECAM_BLENDER_ADDON_SOURCES}
  COMMENT "Zipping the Blender add-on into easecam_blender_addon.zip"
  VERBATIM)
add_custom_target(easecam_blender_addon ALL DEPENDS ${EASECAM_BLENDER_ADDON_ZIP})
# Where the zip is, for the add-on's test (tests/interop/test_blender_addon.cpp).
set_target_properties(easecam_blender_addon PROPERTIES EASECAM_ZIP ${EASECAM_BLENDER_ADDON_ZIP})
install(FILES ${EASECAM_BLENDER_ADDON_ZIP} ${CMAKE_CURRENT_SOURCE_DIR}/blender/README.md
        DESTINATION share/easecam/blender)

# --- packaging (docs/packaging.md) ---
# Man pages, shell completion and docs beside the binary, in install component host; an
# install() of host_tool/ without a COMPONENT lands there too (the default set at the top).
include(EasecamHostPackage)
easecam_host_package_files(easecam)
