#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The systemd unit as installed: `systemd-analyze verify` accepts it, and `systemd-analyze security` rates its
# exposure at most 2.5 (printed). Exit 77 (skipped) without systemd-analyze.
# Usage: unit_file_test.sh BUILD_DIR
set -euo pipefail
build=$1
if ! command -v systemd-analyze >/dev/null; then echo "skipped: no systemd-analyze"; exit 77; fi
tmp=$(mktemp -d /tmp/followd-unit-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
DESTDIR="$tmp/root" cmake --install "$build" --prefix /usr >/dev/null
unit="$tmp/root/usr/lib/systemd/system/followd.service"
grep -q "^ExecStart=/usr/bin/followd run --config /etc/followd/followd.yaml" "$unit"
# verify checks that the executables exist: point the copy at the installed tree.
sed "s|/usr/bin/followd|$tmp/root/usr/bin/followd|g" "$unit" >"$tmp/followd.service"
systemd-analyze verify "$tmp/followd.service"
echo "ok: systemd-analyze verify"
report=$(systemd-analyze security --offline=yes "$tmp/followd.service")
score=$(sed -n 's/.*Overall exposure level for followd.service: \([0-9.]*\).*/\1/p' <<<"$report")
[[ -n "$score" ]] || { echo "FAIL: no exposure score in: $report" >&2; exit 1; }
echo "systemd-analyze security exposure: $score (goal <= 2.5)"
awk -v s="$score" 'BEGIN { exit !(s <= 2.5) }' || { echo "FAIL: exposure $score > 2.5" >&2; exit 1; }
# The sandbox must leave the daemon its devices and its directories.
for key in "DevicePolicy=closed" "DeviceAllow=char-video4linux rw" "DeviceAllow=char-ttyUSB rw" \
           "DeviceAllow=char-i2c rw" "StateDirectory=followd" "ConfigurationDirectory=followd" \
           "SupplementaryGroups=video dialout i2c" "Type=notify" "WatchdogSec=2s"; do
  grep -qxF "$key" "$unit" || { echo "FAIL: the unit lacks $key" >&2; exit 1; }
done
echo "ok: the unit keeps the daemon's devices and directories"
