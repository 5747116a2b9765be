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

followd_test(system_scenarios_test SOURCES scenarios_test.cpp run_process.cpp LIBS followd_core LABELS "system;scenario")
add_dependencies(system_scenarios_test followd)
