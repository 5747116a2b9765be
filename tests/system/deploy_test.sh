#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# scripts/package and scripts/deploy against a real sshd on 127.0.0.1 with generated keys, into a staging root
# with its own dpkg database (dpkg --root; the maintainer scripts run with DPKG_ROOT): the package's files land
# with their modes and owners and the unit is enabled, an upgrade keeps the user's edited config, a package
# whose binary does not come up is rolled back to the last one that did, --dry-run changes nothing, and
# removal keeps the config while purge removes it. The packages hold this build's binary, for this machine's
# architecture (scripts/package --unchecked); the static aarch64 package is checked by lintian in its own run.
# Exit 77 (skipped) without sshd, dpkg-deb or root.
# Usage: deploy_test.sh SOURCE_DIR BUILD_DIR FOLLOWD_BINARY
set -euo pipefail
src=$1 build=$2 binary=$3
sshd=/usr/sbin/sshd
if [[ ! -x $sshd ]]; then echo "skipped: no $sshd (scripts/setup-deps installs openssh-server)"; exit 77; fi
if [[ $(id -u) -ne 0 ]]; then echo "skipped: sshd for a staging deploy needs root here"; exit 77; fi
if ! command -v dpkg-deb >/dev/null; then echo "skipped: no dpkg-deb"; exit 77; fi

tmp=$(mktemp -d /tmp/followd-deploy-test.XXXXXX)
sshd_pid=""
cleanup() {
  if [[ -n "$sshd_pid" ]]; then kill "$sshd_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

ssh-keygen -q -t ed25519 -N "" -f "$tmp/host_key"
ssh-keygen -q -t ed25519 -N "" -f "$tmp/client_key"
cp "$tmp/client_key.pub" "$tmp/authorized_keys"
chmod 600 "$tmp/authorized_keys"
mkdir -p /run/sshd
port=$((20000 + $$ % 20000))
cat >"$tmp/sshd_config" <<CFG
Port $port
ListenAddress 127.0.0.1
HostKey $tmp/host_key
AuthorizedKeysFile $tmp/authorized_keys
PidFile $tmp/sshd.pid
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
Subsystem sftp internal-sftp
CFG
"$sshd" -D -e -f "$tmp/sshd_config" 2>"$tmp/sshd.log" &
sshd_pid=$!
for _ in $(seq 100); do
  (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break
  sleep 0.1
done

root="$tmp/root"
mkdir -p "$root"
deploy() {
  "$src/scripts/deploy" --host root@127.0.0.1 --port "$port" --identity "$tmp/client_key" \
    --ssh-option "-o StrictHostKeyChecking=no -o UserKnownHostsFile=$tmp/known_hosts" --root "$root" "$@"
}
mode_owner() { stat -c '%a %U %G' "$1"; }
installed() { dpkg-query --root="$root" -W -f='${db:Status-Status} ${Version}' followd 2>/dev/null || true; }
package() { "$src/scripts/package" --build "$build" --unchecked --out "$tmp/packages" "$@"; }
packaged_binary_is() { dpkg-deb --fsys-tarfile "$1" | tar -xO ./usr/bin/followd | cmp -s - "$root/usr/bin/followd"; }

pkg1=$(package --version 0.1.0~t1) || fail "scripts/package"
pkg2=$(package --version 0.1.0~t2) || fail "scripts/package"
printf '#!/bin/sh\nexit 1\n' >"$tmp/broken"
chmod +x "$tmp/broken"
pkg3=$(package --version 0.1.0~t3 --binary "$tmp/broken") || fail "scripts/package (broken binary)"
for f in etc/followd/followd.yaml; do
  dpkg-deb --ctrl-tarfile "$pkg1" | tar -xO ./conffiles | grep -qx "/$f" || fail "$f is not a conffile"
done
echo "ok: packages built"

# 1. A first deploy installs the package: files root-owned with their modes, the unit enabled, the user made.
out=$(deploy --package "$pkg1" 2>&1) || fail "first deploy: $out"
[[ $(installed) == "installed 0.1.0~t1" ]] || fail "dpkg says '$(installed)'"
[[ $(mode_owner "$root/usr/bin/followd") == "755 root root" ]] || fail "binary: $(mode_owner "$root/usr/bin/followd")"
for f in lib/systemd/system/followd.service lib/udev/rules.d/60-followd.rules \
         usr/lib/sysusers.d/followd.conf etc/followd/followd.yaml usr/share/followd/scenarios/straight.yaml; do
  [[ -f "$root/$f" ]] || fail "missing $f"
  [[ $(mode_owner "$root/$f") == "644 root root" ]] || fail "$f: $(mode_owner "$root/$f")"
done
packaged_binary_is "$pkg1" || fail "the installed binary is not the packaged one"
grep -q "^ExecStart=/usr/bin/followd run --config /etc/followd/followd.yaml" \
  "$root/lib/systemd/system/followd.service" || fail "the unit does not name the installed paths"
[[ -L "$root/etc/systemd/system/multi-user.target.wants/followd.service" ]] || fail "the unit was not enabled"
grep -q '^followd:' "$root/etc/passwd" || fail "systemd-sysusers did not make the followd user"
[[ -f "$root/var/lib/followd-deploy/current.deb" ]] || fail "the package that came up was not kept"
for s in "would run: systemctl is-active followd.service" "followd is up"; do
  grep -qF "$s" <<<"$out" || fail "first deploy did not print '$s': $out"
done
echo "ok: first deploy"

# 2. The user edits the config; an upgrade keeps it (a conffile) and keeps the package it replaced.
echo "# the robot's own tuning" >>"$root/etc/followd/followd.yaml"
edited=$(cat "$root/etc/followd/followd.yaml")
out=$(deploy --package "$pkg2" 2>&1) || fail "second deploy: $out"
[[ $(installed) == "installed 0.1.0~t2" ]] || fail "dpkg says '$(installed)' after the upgrade"
[[ $(cat "$root/etc/followd/followd.yaml") == "$edited" ]] || fail "the edited config was replaced"
cmp -s "$root/var/lib/followd-deploy/previous.deb" "$pkg1" || fail "the previous package was not kept"
cmp -s "$root/var/lib/followd-deploy/current.deb" "$pkg2" || fail "the new package was not kept"
echo "ok: an upgrade keeps the edited config"

# 3. A package whose binary does not run: the last package that came up is reinstalled.
if out=$(deploy --package "$pkg3" 2>&1); then fail "a broken package deployed without error: $out"; fi
grep -qF "rolled back to followd 0.1.0~t2" <<<"$out" || fail "no rollback: $out"
[[ $(installed) == "installed 0.1.0~t2" ]] || fail "dpkg says '$(installed)' after the rollback"
packaged_binary_is "$pkg2" || fail "the broken binary is still installed"
cmp -s "$root/var/lib/followd-deploy/current.deb" "$pkg2" || fail "the broken package was kept as current"
[[ $(cat "$root/etc/followd/followd.yaml") == "$edited" ]] || fail "the rollback replaced the edited config"
echo "ok: a broken package is rolled back"

# 4. --dry-run prints the steps and changes nothing.
before=$(find "$root" -type f -printf '%p %s %T@\n' | sort)
out=$(deploy --package "$pkg2" --dry-run 2>&1) || fail "dry run: $out"
grep -qF "+ scp" <<<"$out" || fail "dry run did not print the copy: $out"
grep -qF -- "--force-script-chrootless" <<<"$out" || fail "dry run did not print the install: $out"
[[ $(find "$root" -type f -printf '%p %s %T@\n' | sort) == "$before" ]] || fail "dry run changed files"
echo "ok: --dry-run changes nothing"

# 5. Removal keeps the config and the user's edit; purge removes them.
dpkg --root="$root" --force-script-chrootless --log=/dev/null -r followd >/dev/null || fail "dpkg -r"
[[ ! -e "$root/usr/bin/followd" ]] || fail "remove left the binary"
[[ $(cat "$root/etc/followd/followd.yaml") == "$edited" ]] || fail "remove touched the config"
[[ $(installed) == "config-files 0.1.0~t2" ]] || fail "after remove dpkg says '$(installed)'"
dpkg --root="$root" --force-script-chrootless --log=/dev/null -P followd >/dev/null || fail "dpkg -P"
[[ ! -e "$root/etc/followd" ]] || fail "purge left /etc/followd: $(ls -A "$root/etc/followd")"
[[ -z $(installed) || $(installed) == "not-installed "* ]] || fail "after purge dpkg says '$(installed)'"
echo "ok: remove keeps the config, purge removes it"

# 6. Bad arguments are named.
if out=$("$src/scripts/deploy" --root relative 2>&1); then fail "relative --root accepted"; fi
grep -qF -- "--root expects an absolute path" <<<"$out" || fail "$out"
if out=$("$src/scripts/deploy" --package "$tmp/broken" 2>&1); then fail "a non-package accepted"; fi
grep -qF -- "is not a followd package" <<<"$out" || fail "$out"
echo "all deploy checks passed"
