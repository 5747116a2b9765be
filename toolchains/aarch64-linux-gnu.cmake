# SPDX-License-Identifier: Apache-2.0
# Cross toolchain: Debian's aarch64-linux-gnu GCC against an arm64 sysroot made by scripts/make-sysroot.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

if(NOT FOLLOWD_SYSROOT)
  if(DEFINED ENV{FOLLOWD_SYSROOT})
    set(FOLLOWD_SYSROOT "$ENV{FOLLOWD_SYSROOT}")
  elseif(DEFINED ENV{FOLLOWD_CACHE})
    set(FOLLOWD_SYSROOT "$ENV{FOLLOWD_CACHE}/sysroot-arm64")
  else()
    set(FOLLOWD_SYSROOT "$ENV{HOME}/.cache/followd/sysroot-arm64")
  endif()
endif()
set(FOLLOWD_SYSROOT "${FOLLOWD_SYSROOT}" CACHE PATH "arm64 sysroot (scripts/make-sysroot)")
# try_compile projects read this file again: they must see the same sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES FOLLOWD_SYSROOT)
if(NOT EXISTS "${FOLLOWD_SYSROOT}/usr/include")
  message(FATAL_ERROR "arm64 sysroot not found at ${FOLLOWD_SYSROOT}: run scripts/make-sysroot")
endif()

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT "${FOLLOWD_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${FOLLOWD_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_CROSSCOMPILING_EMULATOR "qemu-aarch64;-L;${FOLLOWD_SYSROOT}")

# pkg-config must look inside the sysroot only.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${FOLLOWD_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR} "${FOLLOWD_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${FOLLOWD_SYSROOT}/usr/share/pkgconfig")
# The sysroot's shared libraries link each other through the multiarch directory.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${FOLLOWD_SYSROOT}/usr/lib/aarch64-linux-gnu -Wl,-rpath-link,${FOLLOWD_SYSROOT}/lib/aarch64-linux-gnu")
