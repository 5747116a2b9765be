#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# scripts/deploy installs the arm64 package into the running box: followd.service is active (READY) within
# its TimeoutStartSec, the journal has its start lines and the status file is there.
source "$(dirname "$0")/lib.sh"
deb=$(package)
note "deploy: deploying $(basename "$deb")"
start=$(date +%s)
deploy --package "$deb" || fail "scripts/deploy failed"
note "deploy: deploy took $(($(date +%s) - start)) s"
active || fail "followd.service is not active after the deploy"
limit_us=$(in_box systemctl show -p TimeoutStartUSec --value followd.service)
started=$(in_box systemctl show -p ExecMainStartTimestampMonotonic --value followd.service)
ready=$(in_box systemctl show -p ActiveEnterTimestampMonotonic --value followd.service)
note "deploy: start to READY: $(((ready - started) / 1000)) ms (TimeoutStartSec $limit_us)"
((ready - started < 30000000)) || fail "READY took $(((ready - started) / 1000)) ms"
journal=$(in_box journalctl -b -u followd.service --no-pager -o cat)
grep -q 'running: control loop at 50 Hz, 2 camera(s)' <<<"$journal" || { echo "$journal"; fail "no start line"; }
in_box test -s /run/followd/status.json || fail "no status file at /run/followd/status.json"
note "deploy: status: state $(status state), kobuki $(status kobuki.link), config revision $(status config.revision)"
