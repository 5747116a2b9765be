#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A reboot of the box: followd comes up by itself; the time from the kernel's start to READY is printed.
source "$(dirname "$0")/lib.sh"
box reboot
wait_until 120 "followd active after the reboot" active >/dev/null
ready=$(in_box systemctl show -p ActiveEnterTimestampMonotonic --value followd.service)
note "reboot: power-on to READY: $(awk -v u="$ready" 'BEGIN { printf "%.1f", u / 1e6 }') s (kernel start to READY, the box's monotonic clock)"
note "reboot: $(in_box systemd-analyze time --no-pager 2>/dev/null | head -n 1)"
link_up() { [[ $(status kobuki.link) == up ]]; }
wait_until 30 "the Kobuki link up after the reboot" link_up >/dev/null
status_ok() { [[ $(status 'cameras[0].frames') -gt 10 && $(status 'cameras[1].frames') -gt 10 ]]; }
wait_until 30 "both cameras capturing after the reboot" status_ok >/dev/null
# Every device class the sandbox admits resolved at the start (their modules loaded before it).
if in_box journalctl -b -u followd.service --no-pager -o cat | grep -Ei 'permission denied|operation not permitted'; then
  fail "the sandbox refused a device after the reboot (above)"
fi
