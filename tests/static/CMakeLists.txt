# SPDX-License-Identifier: Apache-2.0
# Checks of the static aarch64 binary. They run it under qemu-aarch64 with no library path: it has nothing to
# load. `scripts/test --preset arm64-static` builds it and runs them.
set(FOLLOWD_STATIC_SIZE_LIMIT 16777216 CACHE STRING "Largest stripped size of the static binary, in bytes")
set(bin $<TARGET_FILE:followd>)
find_program(FOLLOWD_QEMU qemu-aarch64 REQUIRED)

add_test(NAME static.binary COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_binary.sh ${bin} ${CMAKE_STRIP}
                                    ${FOLLOWD_STATIC_SIZE_LIMIT})
add_test(NAME static.version COMMAND ${FOLLOWD_QEMU} ${bin} --version)
set_tests_properties(static.version PROPERTIES PASS_REGULAR_EXPRESSION "aarch64.*static")
foreach(config followd.sample.yaml sim.yaml)
  add_test(NAME static.check-config.${config}
           COMMAND ${FOLLOWD_QEMU} ${bin} check-config --config ${PROJECT_SOURCE_DIR}/config/${config})
endforeach()
# The robot's config as the package installs it, with the cameras' nominal camera_info beside it.
add_test(NAME static.check-config.followd.yaml
         COMMAND ${FOLLOWD_QEMU} ${bin} check-config --config ${PROJECT_SOURCE_DIR}/config/followd.yaml
                 --set cameras.front.camera_info=${PROJECT_SOURCE_DIR}/config/camera-nominal.yaml
                 --set cameras.rear.camera_info=${PROJECT_SOURCE_DIR}/config/camera-nominal.yaml)
add_test(NAME static.detect COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_detect.sh ${FOLLOWD_QEMU} ${bin}
                                    ${PROJECT_SOURCE_DIR}/tests/data)
# 20 s of the walk-around scenario in lockstep with rendered IR frames through the emulated cameras, the IR
# detector, the pose solver and the particle filter; followd exits 1 when a bar is missed.
add_test(NAME static.lockstep-ir
         COMMAND ${FOLLOWD_QEMU} ${bin} sim --lockstep --scenario walk-around --check-bars
                 --report ${CMAKE_CURRENT_BINARY_DIR}/walk-around --set sim_cameras=rendered --set detector=ir)
set_tests_properties(static.lockstep-ir PROPERTIES TIMEOUT 900 LABELS scenario)
# The bring-up tools: doctor against the simulated devices (exit 0: nothing fails), view's HTTP server.
add_test(NAME static.doctor COMMAND ${FOLLOWD_QEMU} ${bin} doctor --seconds 0.5 --set state_dir=/tmp)
add_test(NAME static.view COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_view.sh ${FOLLOWD_QEMU} ${bin})
set_tests_properties(static.view PROPERTIES TIMEOUT 120)
