# SPDX-License-Identifier: Apache-2.0
followd_test(component_kobuki_test
  SOURCES kobuki_driver_test.cpp
  LIBS followd_sim LABELS "component;concurrency")
followd_test(component_i2c_test SOURCES i2c_drivers_test.cpp LIBS followd_sim LABELS component)
followd_test(component_v4l2_test SOURCES v4l2_capture_test.cpp LIBS followd_sim LABELS "component;concurrency")
followd_test(component_daemon_test SOURCES daemon_cameras_test.cpp LIBS followd_app LABELS "component;concurrency")
followd_test(component_reload_test SOURCES reload_test.cpp LIBS followd_app LABELS component)
followd_test(component_doctor_test SOURCES doctor_test.cpp LIBS followd_app LABELS component)
followd_test(component_recorder_test SOURCES recorder_test.cpp LIBS followd_runtime LABELS "component;concurrency")
