#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The watchdog: with the main process stopped (SIGSTOP), systemd kills it and starts a new one within
# WatchdogSec plus RestartSec (and the abort's grace); the last command the simulated base received before
# was zero (the box's robot is idle: no beacon in vivid's patterns).
source "$(dirname "$0")/lib.sh"
pid=$(main_pid)
[[ $pid -gt 0 ]] || fail "no main process"
stopped=$(in_box "cut -d' ' -f1 /proc/uptime; kill -STOP $pid")
# Within the first second: the keep-alive comes every second, so systemd's timeout (and its SIGABRT and
# SIGCONT, which let the daemon run its last moments) comes 1-2 s after the stop.
sleep 0.3
c1=$(kobuki commands)
sleep 0.5
[[ $(kobuki commands) == "$c1" ]] || fail "the base still receives commands from a stopped daemon"
note "watchdog: last command before the stop: speed $(kobuki speed_mmps) mm/s, radius $(kobuki radius_mm) mm"
[[ $(kobuki speed_mmps) == 0 && $(kobuki radius_mm) == 0 ]] || fail "the last command was not zero"
restarted() { local p; p=$(main_pid); [[ $p -gt 0 && $p != "$pid" ]]; }
wait_until 30 "a new main process" restarted >/dev/null
wait_until 30 "followd active again" active >/dev/null
# The times on the box's own clock (the journal's monotonic stamps, seconds since its kernel started).
lines=$(in_box journalctl -u followd.service --no-pager -o short-monotonic | awk -v t="$stopped" '
  { s = $1 $2; gsub(/[][]/, "", s); if (s + 0 >= t + 0) print s, $0 }')
timeout=$(awk '/Watchdog timeout/ { print $1; exit }' <<<"$lines")
starting=$(awk '/Starting followd.service/ { print $1; exit }' <<<"$lines")
ready=$(awk '/Started followd.service/ { print $1; exit }' <<<"$lines")
[[ -n "$timeout" && -n "$starting" && -n "$ready" ]] || { echo "$lines"; fail "no watchdog timeout and restart in the journal"; }
note "watchdog: SIGSTOP at ${stopped} s; watchdog timeout $(awk -v a="$stopped" -v b="$timeout" 'BEGIN { printf "%.2f", b - a }') s later, the restart $(awk -v a="$stopped" -v b="$starting" 'BEGIN { printf "%.2f", b - a }') s, READY again $(awk -v a="$stopped" -v b="$ready" 'BEGIN { printf "%.2f", b - a }') s (WatchdogSec 2 s, RestartSec 2 s)"
awk -v a="$stopped" -v b="$starting" 'BEGIN { exit !(b - a <= 4.5) }' ||
  fail "the restart began more than WatchdogSec + RestartSec (and 0.5 s) after the stop"
