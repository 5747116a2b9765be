#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A reboot of the box: followd comes up by itself; the time from the kernel's start to READY is printed.
source "$(dirname "$0")/lib.sh"
box reboot
wait_until 120 "followd active after the reboot" active >/dev/null
ready=$(in_box systemctl show -p ActiveEnterTimestampMonotonic --value followd.service)
note "power-on to READY: $(awk -v u="$ready" 'BEGIN { printf "%.1f", u / 1e6 }') s (kernel start to READY, the box's monotonic clock)"
in_box systemd-analyze time --no-pager || true
link_up() { [[ $(status kobuki.link) == up ]]; }
wait_until 30 "the Kobuki link up after the reboot" link_up >/dev/null
