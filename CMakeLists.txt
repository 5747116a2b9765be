# SPDX-License-Identifier: Apache-2.0
# followd: a person-following robot daemon for ARM64 boards.
cmake_minimum_required(VERSION 3.25)
project(followd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Rebuilds come from Debian's ccache when it is installed (scripts/setup-deps installs it), across build trees and
# clean clones: paths under the source tree are hashed relative to it and the working directory is left out of the
# hash, so a clone elsewhere hits the same entries. FOLLOWD_CCACHE=OFF builds without it.
option(FOLLOWD_CCACHE "Compile through ccache when it is installed" ON)
find_program(FOLLOWD_CCACHE_PROGRAM ccache)
if(FOLLOWD_CCACHE AND FOLLOWD_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1
                                  ${FOLLOWD_CCACHE_PROGRAM})
endif()

option(FOLLOWD_BUILD_TESTS "Build the test suite" ON)
option(FOLLOWD_BUILD_BENCH "Build the benchmarks" ON)
option(FOLLOWD_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(FOLLOWD_STATIC "Link followd statically" OFF)
set(FOLLOWD_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address;undefined' or 'thread'")

if(FOLLOWD_SANITIZE)
  list(JOIN FOLLOWD_SANITIZE "," _san)
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_san})
endif()

if(FOLLOWD_STATIC)
  # Static archives only: OpenCV and LibSerial from scripts/static-deps (FOLLOWD_STATIC_PREFIX, on the toolchain's
  # find root path), yaml-cpp and libi2c as Debian ships them in the sysroot.
  set(CMAKE_FIND_LIBRARY_SUFFIXES .a)
  set(OpenCV_STATIC ON)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc calib3d aruco imgcodecs)
# libjpeg-turbo directly: the camera path decodes only the window it looks at (jpeg_crop_scanline and
# jpeg_skip_scanlines), which OpenCV's imdecode cannot.
find_package(JPEG REQUIRED)
if(FOLLOWD_STATIC)
  # Debian's yaml-cpp config names only its shared object; the archive beside it is linked instead.
  find_library(FOLLOWD_YAML_CPP_ARCHIVE NAMES libyaml-cpp.a REQUIRED)
  add_library(followd_yaml_cpp INTERFACE)
  target_link_libraries(followd_yaml_cpp INTERFACE ${FOLLOWD_YAML_CPP_ARCHIVE})
  target_include_directories(followd_yaml_cpp SYSTEM INTERFACE $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
  set(FOLLOWD_YAML_CPP followd_yaml_cpp)
  find_path(FOLLOWD_LIBSERIAL_INCLUDE_DIR libserial/SerialPort.h REQUIRED)
  find_library(FOLLOWD_LIBSERIAL_ARCHIVE NAMES libserial.a REQUIRED)
  add_library(followd_libserial INTERFACE)
  target_link_libraries(followd_libserial INTERFACE ${FOLLOWD_LIBSERIAL_ARCHIVE} Threads::Threads)
  target_include_directories(followd_libserial SYSTEM INTERFACE ${FOLLOWD_LIBSERIAL_INCLUDE_DIR})
  set(FOLLOWD_LIBSERIAL followd_libserial)
  set(LIBSERIAL_VERSION 1.0.0)
  find_library(FOLLOWD_I2C_ARCHIVE NAMES libi2c.a REQUIRED)
  set(FOLLOWD_I2C ${FOLLOWD_I2C_ARCHIVE})
  # cpp-httplib header-only (Debian's source package, from scripts/static-deps): no TLS, no compression.
  find_path(FOLLOWD_HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
  add_library(followd_httplib INTERFACE)
  target_include_directories(followd_httplib SYSTEM INTERFACE ${FOLLOWD_HTTPLIB_INCLUDE_DIR})
  target_link_libraries(followd_httplib INTERFACE Threads::Threads)
  set(FOLLOWD_HTTPLIB followd_httplib)
else()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial)
  set(FOLLOWD_YAML_CPP yaml-cpp)
  set(FOLLOWD_LIBSERIAL PkgConfig::LIBSERIAL)
  set(FOLLOWD_I2C i2c)
  # followd view's HTTP server: Debian's libcpp-httplib (built with TLS and compression, which view does not use).
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  set(FOLLOWD_HTTPLIB PkgConfig::HTTPLIB)
endif()

# The MCAP C++ library (header-only, MIT): recordings that Foxglove, Lichtblick and PlotJuggler open. Debian 12
# does not package it; scripts/setup-deps puts upstream's tag, packed and pinned by sha256, in the cache
# (scripts/fetch-mcap), and the build checks the sha256 again before unpacking. Chunks are not compressed: the
# camera frames they mostly hold are JPEG and PNG already (zstd would win back the quarter that base64 adds,
# at the price of libzstd in the static aarch64 build).
set(FOLLOWD_MCAP_SHA256 7be98908d8d6d63c4b8418570821c980efd7a372e4fde4fae9a75ba398327ac3)
if(DEFINED ENV{FOLLOWD_CACHE})
  set(_followd_cache "$ENV{FOLLOWD_CACHE}")
else()
  set(_followd_cache "$ENV{HOME}/.cache/followd")
endif()
set(FOLLOWD_MCAP_TARBALL "${_followd_cache}/downloads/mcap-cpp-2.1.3.tar.gz"
    CACHE FILEPATH "the MCAP C++ library 2.1.3 (scripts/fetch-mcap)")
if(NOT EXISTS "${FOLLOWD_MCAP_TARBALL}")
  message(FATAL_ERROR "${FOLLOWD_MCAP_TARBALL}: missing; scripts/setup-deps (scripts/fetch-mcap) fetches it")
endif()
file(SHA256 "${FOLLOWD_MCAP_TARBALL}" _mcap_sha256)
if(NOT _mcap_sha256 STREQUAL FOLLOWD_MCAP_SHA256)
  message(FATAL_ERROR "${FOLLOWD_MCAP_TARBALL}: sha256 ${_mcap_sha256}, expected ${FOLLOWD_MCAP_SHA256}")
endif()
set(_mcap_dir "${CMAKE_BINARY_DIR}/_deps/mcap-${FOLLOWD_MCAP_SHA256}")
if(NOT EXISTS "${_mcap_dir}/mcap-cpp-2.1.3/cpp/mcap/include/mcap/writer.hpp")
  file(ARCHIVE_EXTRACT INPUT "${FOLLOWD_MCAP_TARBALL}" DESTINATION "${_mcap_dir}")
endif()
add_library(followd_mcap INTERFACE)
target_include_directories(followd_mcap SYSTEM INTERFACE "${_mcap_dir}/mcap-cpp-2.1.3/cpp/mcap/include")
target_compile_definitions(followd_mcap INTERFACE MCAP_COMPRESSION_NO_LZ4 MCAP_COMPRESSION_NO_ZSTD)

# Revision and build facts for `followd --version`.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE FOLLOWD_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FOLLOWD_GIT_REVISION)
  set(FOLLOWD_GIT_REVISION "unknown")
endif()

set(FOLLOWD_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Werror)
if(FOLLOWD_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false maybe-uninitialized warnings inside libstdc++'s <regex> under sanitizer
  # instrumentation (GCC bug 105562); the plain builds keep the warning.
  list(APPEND FOLLOWD_WARNINGS -Wno-maybe-uninitialized)
endif()

include(CTest)
add_subdirectory(src)
if(FOLLOWD_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(FOLLOWD_STATIC AND CMAKE_CROSSCOMPILING AND BUILD_TESTING)
  add_subdirectory(tests/static)
endif()
if(FOLLOWD_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The install layout (`cmake --install BUILD --prefix /usr`, DESTDIR supported): the binary, the systemd unit,
# the sysusers and udev files, and the config in /etc/followd, where an edited config is never replaced.
include(GNUInstallDirs)
install(TARGETS followd RUNTIME DESTINATION bin)
install(FILES systemd/followd.sysusers DESTINATION lib/sysusers.d RENAME followd.conf)
install(FILES systemd/60-followd.rules DESTINATION lib/udev/rules.d)
install(FILES systemd/followd.modules-load DESTINATION lib/modules-load.d RENAME followd.conf)
install(FILES config/followd.sample.yaml config/sim.yaml README.md LICENSE DESTINATION share/doc/followd)
# The scenarios are data `followd sim --scenario NAME` looks up (<prefix>/share/followd/scenarios).
install(DIRECTORY config/scenarios DESTINATION share/followd)
install(CODE "execute_process(COMMAND \${CMAKE_COMMAND} -DPREFIX=\${CMAKE_INSTALL_PREFIX}
                              -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/scripts/install-system.cmake
                              COMMAND_ERROR_IS_FATAL ANY)")
