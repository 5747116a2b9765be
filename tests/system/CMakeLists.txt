# SPDX-License-Identifier: Apache-2.0
followd_test(system_cli_test SOURCES cli_test.cpp run_process.cpp LIBS followd_sim LABELS system)
add_dependencies(system_cli_test followd)
followd_test(system_daemon_test SOURCES daemon_test.cpp run_process.cpp LIBS followd_core LABELS "system;concurrency")
add_dependencies(system_daemon_test followd)

# The deployment: the installed unit (systemd-analyze) and scripts/deploy against a local sshd.
add_test(NAME system_unit_file COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/unit_file_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME system_deploy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.sh ${CMAKE_SOURCE_DIR}
                                    ${CMAKE_BINARY_DIR} $<TARGET_FILE:followd>)
set_tests_properties(system_unit_file system_deploy PROPERTIES LABELS system SKIP_RETURN_CODE 77 TIMEOUT 120)
# Both install the build tree; they must not run at the same time as each other's staging.
set_tests_properties(system_deploy PROPERTIES RESOURCE_LOCK followd_install)
set_tests_properties(system_unit_file PROPERTIES RESOURCE_LOCK followd_install)

# The scenario suite. The rendered variants (frames through the detectors, single-threaded) carry the label
# "rendered": the sanitizer runs leave them out (minutes each under ASan/TSan; the threaded camera path is
# covered there by the component tests).
add_executable(system_scenarios_test scenarios_test.cpp run_process.cpp)
target_compile_options(system_scenarios_test PRIVATE ${FOLLOWD_WARNINGS})
target_link_libraries(system_scenarios_test PRIVATE followd_core GTest::gtest GTest::gtest_main)
target_compile_definitions(system_scenarios_test PRIVATE FOLLOWD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                         FOLLOWD_BINARY="$<TARGET_FILE:followd>")
add_dependencies(system_scenarios_test followd)
gtest_discover_tests(system_scenarios_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-*/ir_*:*/aruco_*:*Rendered:FleetSeeds.*" PROPERTIES LABELS scenario)
gtest_discover_tests(system_scenarios_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     TEST_FILTER "*/ir_*:*/aruco_*:*Rendered:-Identity.*:FleetSeeds.*" PROPERTIES LABELS rendered)
# Minutes on their own: the long runs (`scripts/test --long`), rendered (not under the sanitizers).
gtest_discover_tests(system_scenarios_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     TEST_FILTER "Identity.*" PROPERTIES LABELS long-rendered TIMEOUT 1500 COST 50000)
gtest_discover_tests(system_scenarios_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     TEST_FILTER "FleetSeeds.*" PROPERTIES LABELS long-rendered TIMEOUT 1500 COST 60000)

# The flight recorder's files through the MCAP project's own reader (node, tests/mcap).
add_executable(system_recording_test recording_test.cpp run_process.cpp)
target_compile_options(system_recording_test PRIVATE ${FOLLOWD_WARNINGS})
target_link_libraries(system_recording_test PRIVATE followd_core GTest::gtest GTest::gtest_main)
target_compile_definitions(system_recording_test PRIVATE FOLLOWD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                         FOLLOWD_BINARY="$<TARGET_FILE:followd>")
add_dependencies(system_recording_test followd)
gtest_discover_tests(system_recording_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-RecorderEventsSynthetic.*:RecordingSynthetic.*" PROPERTIES LABELS rendered TIMEOUT 600)
gtest_discover_tests(system_recording_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     TEST_FILTER "RecorderEventsSynthetic.*:RecordingSynthetic.*" PROPERTIES LABELS system TIMEOUT 600)

# The fleet metrics through Debian's prometheus-node-exporter on loopback.
followd_test(system_metrics_test SOURCES metrics_test.cpp run_process.cpp LIBS followd_core LABELS system)
add_dependencies(system_metrics_test followd)

# followd view in a real browser (headless Chromium, installed by scripts/setup-deps).
followd_test(system_view_test SOURCES view_test.cpp run_process.cpp LIBS followd_sim LABELS "system;browser")
add_dependencies(system_view_test followd)

# The soak (tests/system/soak_test.cpp): an hour of faults in the dev run, ten minutes under the sanitizers.
if(FOLLOWD_SANITIZE)
  set(FOLLOWD_SANITIZED 1)
else()
  set(FOLLOWD_SANITIZED 0)
endif()
if("address" IN_LIST FOLLOWD_SANITIZE)
  set(FOLLOWD_ASAN 1)
else()
  set(FOLLOWD_ASAN 0)
endif()
add_executable(system_soak_test soak_test.cpp run_process.cpp)
target_compile_options(system_soak_test PRIVATE ${FOLLOWD_WARNINGS})
target_link_libraries(system_soak_test PRIVATE followd_core GTest::gtest GTest::gtest_main)
target_compile_definitions(system_soak_test PRIVATE FOLLOWD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                    FOLLOWD_BINARY="$<TARGET_FILE:followd>"
                                                    FOLLOWD_SANITIZED=${FOLLOWD_SANITIZED}
                                                    FOLLOWD_ASAN=${FOLLOWD_ASAN})
add_dependencies(system_soak_test followd)
# (One label each: gtest_discover_tests splits a list given to PROPERTIES. A high cost starts them first, so that
# the rest of the suite runs beside them.) The soaks take minutes each: label long, which the quick suite
# (`scripts/test`) leaves out and `scripts/test --long` runs; the hour is long-hour, which the sanitizer runs leave
# out too (they run the ten minutes).
gtest_discover_tests(system_soak_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 TEST_FILTER "*AnHour*"
                     PROPERTIES LABELS long-hour TIMEOUT 1500 COST 100000)
gtest_discover_tests(system_soak_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 TEST_FILTER "*TenMinutes*"
                     PROPERTIES LABELS long TIMEOUT 1500 COST 10000)
gtest_discover_tests(system_soak_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 TEST_FILTER "*RealTime*"
                     PROPERTIES LABELS soak-short TIMEOUT 300 COST 10000)
