# SPDX-License-Identifier: Apache-2.0
# The box's checks (label box): against the arm64 Debian that `scripts/box check` boots under QEMU, in this
# order, one at a time. Not in the quick suite nor in --long: scripts/box check and .ci/run run them.
set(_previous "")
foreach(check deploy sandbox reload watchdog usb upgrade reboot)
  add_test(NAME box.${check} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${check}.sh)
  set_tests_properties(box.${check} PROPERTIES LABELS box RUN_SERIAL ON TIMEOUT 600)
  if(_previous)
    set_tests_properties(box.${check} PROPERTIES DEPENDS ${_previous})
  endif()
  set(_previous box.${check})
endforeach()
