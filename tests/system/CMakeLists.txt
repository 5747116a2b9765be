# SPDX-License-Identifier: Apache-2.0
followd_test(system_cli_test SOURCES cli_test.cpp run_process.cpp LIBS followd_sim LABELS system)
add_dependencies(system_cli_test followd)
followd_test(system_daemon_test SOURCES daemon_test.cpp run_process.cpp LIBS followd_core LABELS "system;concurrency")
add_dependencies(system_daemon_test followd)
