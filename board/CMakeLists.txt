# board/: what runs on the Raspberry Pi class board beside easecamd (USB gadget set-up, systemd
# units, udev rules, default configuration), installed as Debian packages built with CPack:
#   easecamd  (component board): easecamd, units, gadget script, sysusers, board udev rule, config
#   easecam   (component host):  the host tool and the udev rule naming the appliance /dev/easecam
# cpack --config <build>/CPackConfig.cmake -B <build>/packages   (board/README.md, "Install")
include(GNUInstallDirs)

set(EASECAM_BOARD_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# systemd, udev and sysusers read /usr/lib/... (the packages' prefix is /usr); configuration
# goes to /etc whatever the prefix, as Debian packages do.
set(EASECAM_LIBDIR_ROOT lib)
set(EASECAM_ETC /etc)

# easecamd is installed again here under a component (its own install() rule has none): a
# package holds only what its component names. host_tool/ installs into component host itself.
if(TARGET easecamd)
  install(TARGETS easecamd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT board)
  install(FILES systemd/easecamd.service systemd/easecam-gadget.service
          DESTINATION ${EASECAM_LIBDIR_ROOT}/systemd/system COMPONENT board)
  install(PROGRAMS gadget/easecam-gadget DESTINATION ${EASECAM_LIBDIR_ROOT}/easecam COMPONENT board)
  install(FILES sysusers/easecam.conf DESTINATION ${EASECAM_LIBDIR_ROOT}/sysusers.d COMPONENT board)
  install(FILES udev/60-easecam-board.rules DESTINATION ${EASECAM_LIBDIR_ROOT}/udev/rules.d COMPONENT board)
  install(FILES config/easecamd.conf DESTINATION ${EASECAM_ETC}/easecam COMPONENT board)
  install(FILES gadget/easecam-gadget.default DESTINATION ${EASECAM_ETC}/default
          RENAME easecam-gadget COMPONENT board)
  install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/easecamd COMPONENT board)
  foreach(doc configuration.md take-store.md board.md)
    if(EXISTS ${CMAKE_SOURCE_DIR}/docs/${doc})
      install(FILES ${CMAKE_SOURCE_DIR}/docs/${doc} DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/easecamd COMPONENT board)
    endif()
  endforeach()
  list(APPEND EASECAM_PACKAGES board)
endif()
if(TARGET easecam)
  install(FILES udev/70-easecam.rules DESTINATION ${EASECAM_LIBDIR_ROOT}/udev/rules.d COMPONENT host)
  list(APPEND EASECAM_PACKAGES host)
endif()

# Maintainer scripts: CPack wants them under their Debian names.
foreach(pkg_script easecamd.postinst easecamd.prerm easecamd.postrm easecam.postinst)
  string(REPLACE "." ";" parts ${pkg_script})
  list(GET parts 0 pkg)
  list(GET parts 1 script)
  file(COPY debian/${pkg_script} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/deb-${pkg}
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  file(RENAME ${CMAKE_CURRENT_BINARY_DIR}/deb-${pkg}/${pkg_script} ${CMAKE_CURRENT_BINARY_DIR}/deb-${pkg}/${script})
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/deb-easecamd/conffiles
     "${EASECAM_ETC}/easecam/easecamd.conf\n${EASECAM_ETC}/default/easecam-gadget\n")

if(EASECAM_PACKAGES)
  set(CPACK_GENERATOR DEB)
  set(CPACK_PACKAGE_NAME easecam)
  set(CPACK_PACKAGE_VENDOR "easecam project")
  set(CPACK_PACKAGE_CONTACT "easecam project <easecam@localhost>")
  set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_STRIP_FILES ON)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL ${EASECAM_PACKAGES})
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SECTION misc)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    # dpkg --print-architecture would say the build host's architecture.
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  endif()
  set(CPACK_DEBIAN_BOARD_PACKAGE_NAME easecamd)
  set(CPACK_DEBIAN_BOARD_PACKAGE_DEPENDS "systemd (>= 247), udev")
  set(CPACK_DEBIAN_BOARD_PACKAGE_RECOMMENDS "gpiod")
  set(CPACK_COMPONENT_BOARD_DESCRIPTION "easecam appliance firmware for a Raspberry Pi class board
easecamd records a hand gesture on a button press, turns its speed into an animation
timing curve and serves the takes over a USB CDC-ACM gadget link.")
  set(CPACK_DEBIAN_BOARD_PACKAGE_CONTROL_EXTRA
      ${CMAKE_CURRENT_BINARY_DIR}/deb-easecamd/postinst ${CMAKE_CURRENT_BINARY_DIR}/deb-easecamd/prerm
      ${CMAKE_CURRENT_BINARY_DIR}/deb-easecamd/postrm ${CMAKE_CURRENT_BINARY_DIR}/deb-easecamd/conffiles)
  set(CPACK_DEBIAN_HOST_PACKAGE_NAME easecam)
  set(CPACK_COMPONENT_HOST_DESCRIPTION "easecam host tool: pulls timing curves from the easecam appliance
Lists and pulls takes over USB serial, turns speed into timing curves and exports them
to animation packages (glTF, Blender, Maya, AE, USD, ...). With a man page per
command, bash and zsh completion, and the udev rule naming the appliance /dev/easecam.")
  set(CPACK_DEBIAN_HOST_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/deb-easecam/postinst)
  set(CPACK_DEBIAN_HOST_PACKAGE_SECTION graphics)
  set(CPACK_DEBIAN_HOST_PACKAGE_SUGGESTS "blender")
  # Stripped binaries in the packages; a native build with debug info keeps it in
  # <package>-dbgsym_<version>_<arch>.ddeb (found by build id): CPackDeb splits and strips
  # then, which it cannot once CPACK_STRIP_FILES has stripped at install. A cross build's
  # objcopy is the build host's, so it strips only (docs/packaging.md).
  if(NOT CMAKE_CROSSCOMPILING AND (CMAKE_BUILD_TYPE MATCHES "^(RelWithDebInfo|Debug)$" OR CMAKE_CXX_FLAGS MATCHES "(^| )-g"))
    set(CPACK_STRIP_FILES OFF)
    set(CPACK_DEBIAN_DEBUGINFO_PACKAGE ON)
  endif()
  include(CPack)
endif()

# The board files checked in CI: systemd-analyze verify, udev rule syntax, shellcheck, the
# default configuration against easecamd, and the packages' contents (board/check.sh).
if(EASECAM_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  set(check_args --source ${CMAKE_SOURCE_DIR} --build ${CMAKE_BINARY_DIR})
  if(TARGET easecamd)
    list(APPEND check_args --easecamd $<TARGET_FILE:easecamd>)
  endif()
  add_test(NAME board_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check.sh ${check_args})
  set_tests_properties(board_files PROPERTIES LABELS board TIMEOUT 300)
endif()
