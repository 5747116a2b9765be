#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The static binary's HTTP server: followd view under qemu serves its page and the status of both simulated
# cameras on a loopback port it picks.
set -euo pipefail
qemu=$1 bin=$2
out=$(mktemp) status=$(mktemp)
trap 'kill "$pid" 2>/dev/null || true; rm -f "$out" "$status"' EXIT
"$qemu" "$bin" view --bind 127.0.0.1:0 --duration 60 --set state_dir=/tmp >"$out" 2>&1 &
pid=$!
url=""
for _ in $(seq 1 300); do
  url=$(sed -n 's/.*serving \(http[^ ]*\).*/\1/p' "$out")
  [[ -n "$url" ]] && break
  sleep 0.1
done
[[ -n "$url" ]] || { cat "$out" >&2; echo "check_view: no URL printed" >&2; exit 1; }
curl -fsS "$url" | grep -q "<title>followd view</title>"
for _ in $(seq 1 100); do
  curl -fsS "${url}status.json" >"$status"
  grep -q '"camera":"front","[^}]*"state":"streaming"' "$status" && grep -q '"camera":"rear","[^}]*"state":"streaming"' "$status" && break
  sleep 0.2
done
grep -q '"camera":"rear","[^}]*"state":"streaming"' "$status" || { cat "$status" >&2; exit 1; }
curl -fsS -o /dev/null "${url}frame/front.jpg"
kill -TERM "$pid"
wait "$pid"
echo "check_view: $url served both cameras"
