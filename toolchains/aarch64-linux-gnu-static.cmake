# SPDX-License-Identifier: Apache-2.0
# Cross toolchain for the static aarch64 build: the aarch64 toolchain against the static sysroot made by
# `scripts/make-sysroot --static`, and the OpenCV and LibSerial archives that
# scripts/static-deps built into FOLLOWD_STATIC_PREFIX. (CMake's platform files set the library suffixes after
# this file: a project asks for static archives after project(), as followd's CMakeLists.txt does.)
if(NOT FOLLOWD_SYSROOT AND NOT DEFINED ENV{FOLLOWD_SYSROOT})
  if(DEFINED ENV{FOLLOWD_CACHE})
    set(FOLLOWD_SYSROOT "$ENV{FOLLOWD_CACHE}/sysroot-arm64-static")
  else()
    set(FOLLOWD_SYSROOT "$ENV{HOME}/.cache/followd/sysroot-arm64-static")
  endif()
endif()
include(${CMAKE_CURRENT_LIST_DIR}/aarch64-linux-gnu.cmake)

# Nothing to load at run time: qemu runs the binary without a library path.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)

if(NOT FOLLOWD_STATIC_PREFIX AND DEFINED ENV{FOLLOWD_STATIC_PREFIX})
  set(FOLLOWD_STATIC_PREFIX "$ENV{FOLLOWD_STATIC_PREFIX}")
endif()
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES FOLLOWD_STATIC_PREFIX)
if(FOLLOWD_STATIC_PREFIX)
  list(APPEND CMAKE_FIND_ROOT_PATH "${FOLLOWD_STATIC_PREFIX}")
endif()
