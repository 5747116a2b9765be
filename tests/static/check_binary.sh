#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The static aarch64 binary: an aarch64 ELF, statically linked (no interpreter, no shared library), and its
# stripped size within the limit. Usage: check_binary.sh BINARY STRIP LIMIT_BYTES
set -euo pipefail
bin=$1 strip=$2 limit=$3
what=$(file -L "$bin")
echo "$what"
[[ "$what" == *"ARM aarch64"* ]] || { echo "FAIL: not an aarch64 binary" >&2; exit 1; }
[[ "$what" == *"statically linked"* ]] || { echo "FAIL: not statically linked" >&2; exit 1; }
if readelf -lW "$bin" | grep -q 'INTERP\|Requesting program interpreter'; then
  echo "FAIL: has a program interpreter" >&2; exit 1
fi
if readelf -dW "$bin" 2>/dev/null | grep -q NEEDED; then
  echo "FAIL: needs shared libraries:" >&2; readelf -dW "$bin" | grep NEEDED >&2; exit 1
fi
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
"$strip" -o "$tmp" "$bin"
size=$(stat -c %s "$tmp")
awk -v s="$size" -v l="$limit" -v u="$(stat -c %s "$bin")" \
  'BEGIN { printf "stripped size %d bytes (%.2f MiB), limit %d bytes (%.2f MiB), unstripped %d bytes\n", s, s / 1048576, l, l / 1048576, u }' 
((size <= limit)) || { echo "FAIL: stripped size over the limit" >&2; exit 1; }
