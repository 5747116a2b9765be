# SPDX-License-Identifier: Apache-2.0
followd_test(unit_core_test
  SOURCES core/config_test.cpp core/log_test.cpp core/seqlock_test.cpp core/atomic_file_test.cpp
  LIBS followd_core LABELS unit)
followd_test(unit_kobuki_test
  SOURCES drivers/kobuki_protocol_test.cpp drivers/kobuki_parser_test.cpp drivers/kobuki_diff_drive_test.cpp
          drivers/kobuki_odometry_test.cpp
  LIBS followd_drivers LABELS unit)
