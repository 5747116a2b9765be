#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# scripts/deploy against a real sshd on 127.0.0.1 with generated keys, into a staging root: the files land
# with the right modes and owners, a second deploy keeps the user's edited config, a broken binary is rolled
# back, and --dry-run changes nothing. Exit 77 (skipped) without sshd or root.
# Usage: deploy_test.sh SOURCE_DIR BUILD_DIR FOLLOWD_BINARY
set -euo pipefail
src=$1 build=$2 binary=$3
sshd=/usr/sbin/sshd
if [[ ! -x $sshd ]]; then echo "skipped: no $sshd (scripts/setup-deps installs openssh-server)"; exit 77; fi
if [[ $(id -u) -ne 0 ]]; then echo "skipped: sshd for a staging deploy needs root here"; exit 77; fi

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
deploy() {
  "$src/scripts/deploy" --host root@127.0.0.1 --port "$port" --identity "$tmp/client_key" \
    --ssh-option "-o StrictHostKeyChecking=no -o UserKnownHostsFile=$tmp/known_hosts" \
    --root "$root" --build-dir "$build" "$@"
}
mode_owner() { stat -c '%a %U %G' "$1"; }

# 1. A first deploy lays out the files, root-owned, with their modes, and prints the systemd steps.
out=$(deploy --binary "$binary" 2>&1) || fail "first deploy: $out"
[[ $(mode_owner "$root/usr/bin/followd") == "755 root root" ]] || fail "binary: $(mode_owner "$root/usr/bin/followd")"
for f in usr/lib/systemd/system/followd.service usr/lib/udev/rules.d/60-followd.rules \
         usr/lib/sysusers.d/followd.conf etc/followd/followd.yaml; do
  [[ -f "$root/$f" ]] || fail "missing $f"
  [[ $(mode_owner "$root/$f") == "644 root root" ]] || fail "$f: $(mode_owner "$root/$f")"
done
cmp -s "$root/usr/bin/followd" "$binary" || fail "the deployed binary is not the one given"
grep -q "^ExecStart=/usr/bin/followd run --config /etc/followd/followd.yaml" \
  "$root/usr/lib/systemd/system/followd.service" || fail "the unit does not name the installed paths"
for s in "would run: systemd-sysusers" "would run: systemctl daemon-reload" "would run: udevadm control --reload" \
         "would run: systemctl restart followd.service" "followd is up"; do
  grep -qF "$s" <<<"$out" || fail "first deploy did not print '$s': $out"
done
echo "ok: first deploy"

# 2. The user edits the config; a second deploy keeps it and puts the new defaults beside it.
echo "# the robot's own tuning" >>"$root/etc/followd/followd.yaml"
edited=$(cat "$root/etc/followd/followd.yaml")
out=$(deploy --binary "$binary" 2>&1) || fail "second deploy: $out"
[[ $(cat "$root/etc/followd/followd.yaml") == "$edited" ]] || fail "the edited config was replaced"
cmp -s "$root/etc/followd/followd.yaml.dist" "$src/config/followd.yaml" || fail "no .dist beside the edited config"
[[ -f "$root/usr/bin/followd.previous" ]] || fail "no previous binary kept"
echo "ok: second deploy keeps the edited config"

# 3. A broken binary does not come up: the previous one is put back.
printf '#!/bin/sh\nexit 1\n' >"$tmp/broken"
chmod +x "$tmp/broken"
if out=$(deploy --binary "$tmp/broken" 2>&1); then fail "a broken binary deployed without error: $out"; fi
grep -qF "rolled back to the previous binary" <<<"$out" || fail "no rollback: $out"
cmp -s "$root/usr/bin/followd" "$binary" || fail "the broken binary is still installed"
echo "ok: a broken binary is rolled back"

# 4. --dry-run prints the steps and changes nothing.
before=$(find "$root" -type f -printf '%p %s %T@\n' | sort)
out=$(deploy --binary "$binary" --dry-run 2>&1) || fail "dry run: $out"
grep -qF "+ scp" <<<"$out" || fail "dry run did not print the copy: $out"
grep -qF "+ mv -f $root/usr/bin/followd.new $root/usr/bin/followd" <<<"$out" || fail "dry run: $out"
[[ $(find "$root" -type f -printf '%p %s %T@\n' | sort) == "$before" ]] || fail "dry run changed files"
echo "ok: --dry-run changes nothing"

# 5. Bad arguments are named.
if out=$("$src/scripts/deploy" --root relative 2>&1); then fail "relative --root accepted"; fi
grep -qF -- "--root expects an absolute path" <<<"$out" || fail "$out"
echo "all deploy checks passed"
