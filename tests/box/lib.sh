# SPDX-License-Identifier: Apache-2.0
# Shared by the box's checks (label box): each runs against the box that `scripts/box check` (or `scripts/box
# boot`) started, through `scripts/box`'s verbs, and fails with the line that says why.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
run=${FOLLOWD_BOX_RUN:-$root/build/box}
box() { "$root/scripts/box" --run "$run" "$@"; }
in_box() { box ssh "$@"; }
fail() { echo "FAIL: $*" >&2; exit 1; }
# note TEXT: a figure of the check, printed and kept in the run's figures.log (scripts/box check prints it).
note() { echo "[$(date -u +%H:%M:%S)] $*" | tee -a "$run/figures.log"; }
[[ -f "$run/qemu.pid" ]] && kill -0 "$(cat "$run/qemu.pid")" 2>/dev/null ||
  { echo "the box is not running (scripts/box boot)" >&2; exit 1; }

# json FILE_TEXT EXPR: a field of a JSON document (node, which the suite's setup installs).
json() { node -e 'const d=JSON.parse(require("fs").readFileSync(0,"utf8"));const v=eval("d."+process.argv[1]);
  console.log(typeof v==="object"?JSON.stringify(v):v)' "$1"; }
status() { in_box cat /run/followd/status.json | json "$1"; }
kobuki() { json "$1" <"$run/kobuki.json"; }
# wait_until SECONDS DESCRIPTION CMD...: polls CMD until it succeeds; fails with DESCRIPTION after SECONDS.
wait_until() {
  local limit=$1 what=$2 start
  shift 2
  start=$(date +%s)
  until "$@" >/dev/null 2>&1; do
    (($(date +%s) - start < limit)) || fail "$what: not within $limit s"
    sleep 1
  done
  echo $(($(date +%s) - start))
}
main_pid() { in_box systemctl show -p MainPID --value followd.service; }
active() { [[ $(in_box systemctl is-active followd.service) == active ]]; }
package() {
  local deb
  deb=$(ls -t "$root"/build/packages/followd_*_arm64.deb 2>/dev/null | head -n 1)
  [[ -n "$deb" ]] || fail "no arm64 package in build/packages (scripts/package builds it)"
  echo "$deb"
}
deploy() {
  local key
  key=$(cat "$run/image")/key
  "$root/scripts/deploy" --host root@127.0.0.1 --port "$(cat "$run/port")" --identity "$key" \
    --ssh-option "-o StrictHostKeyChecking=no -o UserKnownHostsFile=/dev/null -o LogLevel=ERROR" "$@"
}
