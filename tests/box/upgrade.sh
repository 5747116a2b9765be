#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# An upgrade keeps an edited /etc/followd/followd.yaml; a package whose daemon cannot come up is rolled back
# by scripts/deploy to the previous one, which is active again.
source "$(dirname "$0")/lib.sh"
deb=$(package)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
version=$(dpkg-deb --field "$deb" Version)
# repack VERSION [BROKEN]: the package again under another version; BROKEN puts in a followd that passes
# --version and check-config but whose daemon exits at once.
repack() {
  rm -rf "$work/tree"
  dpkg-deb -R "$deb" "$work/tree"
  sed -i "s/^Version: .*/Version: $1/" "$work/tree/DEBIAN/control"
  if [[ -n "${2:-}" ]]; then
    printf '#!/bin/sh\ncase "$1" in --version) echo "followd %s (broken)"; exit 0;; check-config) exit 0;; esac\necho "followd: broken on purpose" >&2\nexit 70\n' "$1" \
      >"$work/tree/usr/bin/followd"
  fi
  (cd "$work/tree/DEBIAN" && sed -i '/ usr\/bin\/followd$/d' md5sums 2>/dev/null || true)
  dpkg-deb --root-owner-group -Zxz -b "$work/tree" "$work/followd_$1_arm64.deb" >/dev/null
  echo "$work/followd_$1_arm64.deb"
}
in_box "printf '# edited on the robot: kept across upgrades\n' >>/etc/followd/followd.yaml"
up=$(repack "$version+box1")
deploy --package "$up" || fail "the upgrade to $version+box1 failed"
[[ $(in_box dpkg-query -W -f '\${Version}' followd) == "$version+box1" ]] || fail "not upgraded"
in_box grep -q 'edited on the robot' /etc/followd/followd.yaml || fail "the upgrade lost the edited config"
active || fail "followd is not active after the upgrade"
note "upgrade: upgraded to $version+box1 with the edited config kept"
broken=$(repack "$version+box2" broken)
rc=0
deploy --package "$broken" || rc=$?
((rc != 0)) || fail "scripts/deploy reported a package whose daemon cannot come up as a success"
[[ $(in_box dpkg-query -W -f '\${Version}' followd) == "$version+box1" ]] || fail "not rolled back"
wait_until 30 "followd active again after the rollback" active >/dev/null
in_box grep -q 'edited on the robot' /etc/followd/followd.yaml || fail "the rollback lost the edited config"
note "upgrade: the broken $version+box2 was rolled back to $version+box1, active"
