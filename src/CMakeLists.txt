# SPDX-License-Identifier: Apache-2.0
# One static library per layer; the binary and every test link them, so nothing is compiled twice.

function(followd_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  add_library(followd_${name} STATIC ${L_SOURCES})
  target_include_directories(followd_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(followd_${name} PRIVATE ${FOLLOWD_WARNINGS})
  target_link_libraries(followd_${name} PUBLIC ${L_DEPS})
endfunction()

if(FOLLOWD_STATIC)
  set(FOLLOWD_STATIC_BOOL true)
else()
  set(FOLLOWD_STATIC_BOOL false)
endif()
configure_file(core/build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/build_info.hpp @ONLY)

followd_layer(core
  SOURCES core/result.cpp core/json.cpp core/log.cpp core/config.cpp core/config_schema.cpp core/atomic_file.cpp core/thread_cpu.cpp
  DEPS Eigen3::Eigen ${FOLLOWD_YAML_CPP} Threads::Threads)
target_include_directories(followd_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)

followd_layer(hal
  SOURCES hal/serial_link.cpp hal/i2c_bus.cpp hal/video_device.cpp hal/open_error.cpp
  DEPS followd_core ${FOLLOWD_LIBSERIAL} ${FOLLOWD_I2C})

followd_layer(drivers
  SOURCES drivers/kobuki/protocol.cpp drivers/kobuki/parser.cpp drivers/kobuki/diff_drive.cpp
          drivers/kobuki/odometry.cpp drivers/kobuki/driver.cpp drivers/bno055/bno055.cpp drivers/lidarlite/lidarlite.cpp
          drivers/v4l2/capture.cpp drivers/v4l2/frame_decoder.cpp
          drivers/v4l2/jpeg_restart.cpp
  DEPS followd_hal ${OpenCV_LIBS} JPEG::JPEG)
target_include_directories(followd_drivers SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

followd_layer(perception
  SOURCES perception/camera_model.cpp perception/beacon_pose.cpp perception/ir_detector.cpp perception/aruco_detector.cpp
          perception/fisheye_mapping.cpp perception/observation_builder.cpp
  DEPS followd_core ${OpenCV_LIBS})
target_include_directories(followd_perception SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

followd_layer(tracking
  SOURCES tracking/particle_filter.cpp tracking/assignment.cpp tracking/blink_decoder.cpp
  tracking/people_tracker.cpp
  DEPS followd_core)

followd_layer(control
  SOURCES control/follower.cpp control/safety.cpp control/limits.cpp control/trail.cpp control/trail_planner.cpp
  DEPS followd_core)

followd_layer(record
  SOURCES record/mcap_file.cpp record/mcap_reader.cpp record/foxglove.cpp
  DEPS followd_core followd_mcap)

followd_layer(runtime
  SOURCES runtime/rate_timer.cpp runtime/follow_pipeline.cpp runtime/control_loop.cpp runtime/sd_notify.cpp runtime/i2c_thread.cpp runtime/frame_processor.cpp runtime/camera_thread.cpp runtime/log_queue.cpp runtime/devices.cpp runtime/robot.cpp runtime/telemetry.cpp runtime/recorder.cpp runtime/record_json.cpp
  DEPS followd_drivers followd_tracking followd_control followd_perception followd_record)

followd_layer(sim
  SOURCES sim/kobuki_sim.cpp sim/pty.cpp sim/scenario.cpp sim/world.cpp sim/synthetic_camera.cpp sim/rendered_camera.cpp sim/simulated_devices.cpp sim/i2c_sim.cpp
          sim/ir_renderer.cpp sim/world_scene.cpp sim/marker_renderer.cpp sim/sensor_noise.cpp sim/emulated_v4l2.cpp
          sim/camera_scene.cpp sim/camera_fault.cpp sim/fault_plan.cpp sim/i2c_dev_server.cpp
  DEPS followd_runtime followd_perception)

# The renderers' per-pixel loops are test infrastructure that debug and sanitizer builds run thousands of
# times (rendered lockstep scenarios): they are optimised in every build type.
set_source_files_properties(sim/ir_renderer.cpp sim/marker_renderer.cpp PROPERTIES COMPILE_OPTIONS "-O2")

followd_layer(app
  SOURCES app/cli.cpp app/cmd_config.cpp app/version.cpp app/cmd_kobuki_sim.cpp app/signals.cpp app/cmd_sim.cpp app/run_report.cpp app/cmd_run.cpp app/daemon.cpp app/cmd_calibrate.cpp app/cmd_detect.cpp app/trajectory_plot.cpp app/cmd_plot.cpp app/lockstep.cpp app/doctor.cpp app/cmd_doctor.cpp app/fault_runner.cpp app/view.cpp app/cmd_view.cpp app/cmd_mark.cpp app/replay.cpp app/cmd_replay.cpp
  DEPS followd_sim ${OpenCV_LIBS} ${FOLLOWD_HTTPLIB})
target_include_directories(followd_app PUBLIC ${OpenCV_INCLUDE_DIRS})

add_executable(followd app/main.cpp)
target_compile_options(followd PRIVATE ${FOLLOWD_WARNINGS})
target_link_libraries(followd PRIVATE followd_app)
if(FOLLOWD_STATIC)
  target_link_options(followd PRIVATE -static)
  # The size that ships: the package installs the stripped binary (cmake --install --strip).
  add_custom_command(TARGET followd POST_BUILD
    COMMAND ${CMAKE_STRIP} -o $<TARGET_FILE:followd>.stripped $<TARGET_FILE:followd>
    COMMAND sh -c "echo \"followd: $(stat -c %s \$0) bytes stripped, $(stat -c %s \$1) unstripped\""
            $<TARGET_FILE:followd>.stripped $<TARGET_FILE:followd>
    VERBATIM)
endif()

# The box's I2C chips (scripts/box): the register models behind i2c-dev's ioctls on a CUSE character device,
# with libfuse3 (Debian's libfuse3-dev, whose archive the static build links). Not installed: the box copies
# it into its guest; the robot's package has no use for it.
find_path(FOLLOWD_FUSE3_INCLUDE_DIR fuse3/cuse_lowlevel.h)
find_library(FOLLOWD_FUSE3_LIBRARY NAMES fuse3)
if(FOLLOWD_FUSE3_INCLUDE_DIR AND FOLLOWD_FUSE3_LIBRARY)
  add_executable(followd-box-i2c app/box_i2c_main.cpp)
  target_compile_options(followd-box-i2c PRIVATE ${FOLLOWD_WARNINGS})
  target_include_directories(followd-box-i2c SYSTEM PRIVATE ${FOLLOWD_FUSE3_INCLUDE_DIR}/fuse3)
  target_link_libraries(followd-box-i2c PRIVATE followd_sim ${FOLLOWD_FUSE3_LIBRARY} Threads::Threads ${CMAKE_DL_LIBS})
  if(FOLLOWD_STATIC)
    target_link_options(followd-box-i2c PRIVATE -static)
  endif()
else()
  message(STATUS "libfuse3 not found: followd-box-i2c (the box's I2C chips) is not built")
endif()
