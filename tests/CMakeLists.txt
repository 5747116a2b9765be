# SPDX-License-Identifier: Apache-2.0
# The test suite: unit, component (real drivers against simulated devices), system (the built binary).
find_package(GTest REQUIRED)
include(GoogleTest)

# followd_test(NAME SOURCES ... LIBS ... LABELS ...)
function(followd_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_compile_options(${name} PRIVATE ${FOLLOWD_WARNINGS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE FOLLOWD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             FOLLOWD_BINARY="$<TARGET_FILE:followd>")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

add_subdirectory(unit)
add_subdirectory(component)
add_subdirectory(system)
add_subdirectory(box)
if(FOLLOWD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
