# One warning policy for every target of the project.
set(EASECAM_WARNINGS
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wimplicit-fallthrough -Wmissing-declarations -Wundef)
# GCC 12's -Wrestrict reports std::string's operator+("literal", temporary) as an overlapping
# memcpy once inlining reaches deep enough (GCC bug 105329, fixed in 13): a Release build (-O3)
# stopped on it in export_formats.cpp and config.cpp. Off there, for that compiler only; the
# presets' -O2 builds keep the warning.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND EASECAM_WARNINGS $<$<CONFIG:Release>:-Wno-restrict>)
endif()
if(EASECAM_WERROR)
  list(APPEND EASECAM_WARNINGS -Werror)
endif()

function(easecam_target_warnings target)
  target_compile_options(${target} PRIVATE ${EASECAM_WARNINGS})
endfunction()
