#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The unit's sandbox lets through what the daemon needs: as the followd user, the FTDI port (/dev/kobuki), both
# vivid cameras and the I2C bus (/dev/i2c-1) open with no EPERM or EACCES in the journal; `followd doctor`
# lists the three kinds of device by their udev names; systemd-analyze security's exposure is printed.
source "$(dirname "$0")/lib.sh"
frames() { [[ $(status 'cameras[0].frames') -gt 10 && $(status 'cameras[1].frames') -gt 10 ]]; }
link_up() { [[ $(status kobuki.link) == up ]]; }
wait_until 60 "both cameras capturing" frames >/dev/null
wait_until 30 "the Kobuki link up" link_up >/dev/null
note "sandbox: cameras: $(status 'cameras[0].frames') and $(status 'cameras[1].frames') frames; kobuki $(status kobuki.link), $(status kobuki.packets) packets"
journal=$(in_box journalctl -b -u followd.service --no-pager -o cat)
if grep -Ei 'permission denied|operation not permitted|EPERM|EACCES' <<<"$journal"; then
  fail "the sandbox refused something (journal lines above)"
fi
grep -Ei 'bno055|imu' <<<"$journal" | head -n 5
if grep -Ei 'imu.*(fail|error|no acknowledge)|lidar.*(fail|error)' <<<"$journal"; then
  fail "the I2C chips did not come up (journal lines above)"
fi
# The doctor as the daemon's user, in the unit's own sandbox (its device policy and groups), while the daemon
# is stopped: both would open the same port and cameras.
in_box systemctl stop followd.service
doctor=$(in_box "systemd-run --quiet --wait --pipe --uid=followd --gid=followd \
  -p 'SupplementaryGroups=video dialout i2c' -p DevicePolicy=closed -p 'DeviceAllow=char-video4linux rw' \
  -p 'DeviceAllow=char-ttyUSB rw' -p 'DeviceAllow=char-i2c rw' \
  /usr/bin/followd doctor --config /etc/followd/followd.yaml 2>&1" || true)
in_box systemctl start followd.service
echo "$doctor"
for dev in /dev/kobuki /dev/i2c-1 /dev/followd-cam-front /dev/followd-cam-rear; do
  grep -qF "$dev" <<<"$doctor" || fail "followd doctor does not list $dev"
done
if grep -a '^fail' <<<"$doctor"; then fail "followd doctor failed a check (above)"; fi
exposure=$(in_box systemd-analyze security followd.service --no-pager | tail -n 1)
note "sandbox: systemd-analyze security: $exposure"
