# Cross-build for a 64-bit Raspberry Pi class board (Cortex-A53/A72/A76) on a Debian 12 host.
#   compiler:  Debian's g++-aarch64-linux-gnu (glibc and libstdc++ of the arm64 Debian release)
#   libraries: Debian multiarch, i.e. the :arm64 -dev packages installed beside the amd64 ones
#              (scripts/install-deps.sh --with-cross); no sysroot, they live in
#              /usr/lib/aarch64-linux-gnu and share the arch-independent /usr/include
#   tests:     run on the build host under qemu-user (ctest uses CMAKE_CROSSCOMPILING_EMULATOR)
# Used by the `aarch64` preset: cmake --preset aarch64 && cmake --build --preset aarch64
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(EASECAM_CROSS_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${EASECAM_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${EASECAM_CROSS_TRIPLET}-g++)
# Multiarch layout: find_package/find_library look in lib/aarch64-linux-gnu, never in the
# build host's lib/x86_64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE ${EASECAM_CROSS_TRIPLET})

# pkg-config must see only the arm64 .pc files (plus the arch-independent ones), or it would
# hand out amd64 link paths. The triplet wrapper exists when pkgconf:arm64 is installed;
# otherwise the plain pkg-config with a restricted search path does the same.
find_program(EASECAM_CROSS_PKG_CONFIG NAMES ${EASECAM_CROSS_TRIPLET}-pkg-config NO_CACHE)
if(EASECAM_CROSS_PKG_CONFIG)
  set(PKG_CONFIG_EXECUTABLE ${EASECAM_CROSS_PKG_CONFIG} CACHE FILEPATH "pkg-config for arm64")
else()
  set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${EASECAM_CROSS_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
  set(ENV{PKG_CONFIG_PATH} "")
  set(ENV{PKG_CONFIG_SYSROOT_DIR} "")
endif()

# Unit tests run under Debian's qemu-user. The emulated loader and libc must be the same
# build as the arm64 libraries the tests link: Debian's libc6:arm64 (a dependency of every
# :arm64 -dev package; its loader is /lib/ld-linux-aarch64.so.1), hence `-L /`. The cross
# toolchain's own copy (-L /usr/aarch64-linux-gnu, libc6-arm64-cross) is an older point release;
# mixed with the multiarch libraries it hangs libcamera's tracing constructor (liblttng-ust)
# under qemu 7.2, so it is only the fallback when libc6:arm64 is absent.
find_program(EASECAM_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static NO_CACHE)
if(EASECAM_QEMU_AARCH64)
  if(EXISTS /lib/ld-linux-aarch64.so.1)
    set(EASECAM_QEMU_PREFIX /)
  else()
    set(EASECAM_QEMU_PREFIX /usr/${EASECAM_CROSS_TRIPLET})
  endif()
  set(CMAKE_CROSSCOMPILING_EMULATOR ${EASECAM_QEMU_AARCH64} -L ${EASECAM_QEMU_PREFIX}
      CACHE STRING "Runs aarch64 binaries on the build host")
else()
  get_property(easecam_in_try_compile GLOBAL PROPERTY IN_TRY_COMPILE)
  if(NOT easecam_in_try_compile)
    message(WARNING "easecam: qemu-aarch64 not found, so ctest cannot run the aarch64 tests "
                    "(install it with scripts/install-deps.sh --with-cross)")
  endif()
endif()
