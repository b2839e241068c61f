# The host package's files beside the binary (docs/packaging.md): man pages made by
# Debian's help2man from the built easecam, the bash and zsh completion made by the built
# `easecam completion`, and the operator's docs. All go to install component `host`, which
# board/CMakeLists.txt packages as easecam_<version>_<arch>.deb.
#
# easecam_host_package_files(TARGET): the rules for the easecam executable TARGET, built into
# target easecam_package_files (part of ALL; scripts/package-host.sh builds it by name).
function(easecam_host_package_files target)
  include(GNUInstallDirs)
  # Both run the built program: a cross build cannot, so it packages the binary and docs only.
  if(CMAKE_CROSSCOMPILING)
    message(STATUS "easecam: cross build: no man pages or shell completion (they run the built easecam)")
    set(outputs "")
  else()
    set(out ${CMAKE_CURRENT_BINARY_DIR}/package)
    add_custom_command(
      OUTPUT ${out}/easecam.bash ${out}/_easecam
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND $<TARGET_FILE:${target}> completion bash > ${out}/easecam.bash
      COMMAND $<TARGET_FILE:${target}> completion zsh > ${out}/_easecam
      DEPENDS ${target}
      COMMENT "easecam completion bash|zsh")
    install(FILES ${out}/easecam.bash DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/bash-completion/completions
            RENAME easecam COMPONENT host)
    install(FILES ${out}/_easecam DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/zsh/vendor-completions COMPONENT host)
    set(outputs ${out}/easecam.bash ${out}/_easecam)

    find_program(EASECAM_HELP2MAN help2man)
    if(EASECAM_HELP2MAN)
      set(script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/easecam-manpages.sh)
      add_custom_command(
        OUTPUT ${out}/man1.stamp
        COMMAND bash ${script} $<TARGET_FILE:${target}> ${out}/man1 ${PROJECT_VERSION}
        COMMAND ${CMAKE_COMMAND} -E touch ${out}/man1.stamp
        DEPENDS ${target} ${script}
        COMMENT "easecam man pages (help2man)")
      install(DIRECTORY ${out}/man1 DESTINATION ${CMAKE_INSTALL_MANDIR} COMPONENT host)
      list(APPEND outputs ${out}/man1.stamp)
    else()
      message(STATUS "easecam: help2man not found: no man pages (scripts/install-deps.sh --with-package)")
    endif()
  endif()
  add_custom_target(easecam_package_files ALL DEPENDS ${outputs})

  # The README and docs/ as in the source, so the README's links and its screenshot work.
  install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/easecam COMPONENT host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/easecam/docs
          COMPONENT host FILES_MATCHING PATTERN "*.md" PATTERN "*.png" PATTERN "*.svg"
          PATTERN "evaluation" EXCLUDE)  # the evaluation's 3.7 MB of figures stay in the source
endfunction()
