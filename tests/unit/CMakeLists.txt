# SPDX-License-Identifier: Apache-2.0
followd_test(unit_core_test
  SOURCES core/config_test.cpp core/json_test.cpp core/log_test.cpp core/seqlock_test.cpp core/atomic_file_test.cpp
  LIBS followd_core LABELS unit)
followd_test(unit_kobuki_test
  SOURCES drivers/kobuki_protocol_test.cpp drivers/kobuki_parser_test.cpp drivers/kobuki_diff_drive_test.cpp
          drivers/kobuki_odometry_test.cpp drivers/frame_decoder_test.cpp drivers/open_error_test.cpp
  LIBS followd_drivers LABELS unit)
followd_test(unit_tracking_test SOURCES tracking/particle_filter_test.cpp tracking/people_tracker_test.cpp
  LIBS followd_tracking LABELS unit)
followd_test(unit_control_test
  SOURCES control/follower_test.cpp control/safety_test.cpp control/limits_test.cpp control/trail_test.cpp
          control/trail_planner_test.cpp
  LIBS followd_control LABELS unit)
followd_test(unit_closed_loop_test
  SOURCES control/closed_loop_test.cpp
  LIBS followd_runtime LABELS unit)
followd_test(unit_no_alloc_test
  SOURCES control/no_alloc_test.cpp
  LIBS followd_sim LABELS unit)
followd_test(unit_runtime_test SOURCES runtime/runtime_test.cpp runtime/telemetry_test.cpp runtime/record_json_test.cpp LIBS followd_runtime LABELS "unit;concurrency")
followd_test(unit_perception_test SOURCES perception/ir_detector_test.cpp perception/aruco_test.cpp perception/mapping_test.cpp LIBS followd_sim LABELS unit)
followd_test(unit_fault_plan_test SOURCES sim/fault_plan_test.cpp LIBS followd_app LABELS unit)
followd_test(unit_world_test SOURCES sim/world_test.cpp sim/camera_scene_test.cpp LIBS followd_sim LABELS unit)
followd_test(unit_app_test SOURCES app/run_report_test.cpp LIBS followd_app LABELS unit)
followd_test(unit_i2c_dev_server_test SOURCES sim/i2c_dev_server_test.cpp LIBS followd_sim LABELS unit)
