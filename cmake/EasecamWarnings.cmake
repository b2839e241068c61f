# One warning policy for every target of the project.
set(EASECAM_WARNINGS
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wimplicit-fallthrough -Wmissing-declarations -Wundef)
if(EASECAM_WERROR)
  list(APPEND EASECAM_WARNINGS -Werror)
endif()

function(easecam_target_warnings target)
  target_compile_options(${target} PRIVATE ${EASECAM_WARNINGS})
endfunction()
