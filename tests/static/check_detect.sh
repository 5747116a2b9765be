#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `followd detect` on a rendered IR frame (PNG through the static libpng and zlib) finds the beacon at 2 m
# straight ahead, and the ArUco detector reads OpenCV's marker photo (JPEG through the static libjpeg).
# Usage: check_detect.sh EMULATOR BINARY DATA_DIR
set -euo pipefail
emu=$1 bin=$2 data=$3
out=$("$emu" "$bin" detect --detector ir "$data/ir/beacon-2m-ahead.png")
echo "$out"
range=$(sed -n 's/.*"range_m": \([0-9.e+-]*\).*/\1/p' <<<"$out")
bearing=$(sed -n 's/.*"bearing_rad": \([0-9.e+-]*\).*/\1/p' <<<"$out")
[[ -n "$range" && -n "$bearing" ]] || { echo "FAIL: no beacon detected" >&2; exit 1; }
awk -v r="$range" -v b="$bearing" 'BEGIN { exit !(r > 1.85 && r < 2.15 && b > -0.02 && b < 0.02) }' ||
  { echo "FAIL: beacon at range $range m, bearing $bearing rad; expected 2 m, 0 rad" >&2; exit 1; }
out=$("$emu" "$bin" detect --detector aruco --dictionary DICT_6X6_250 "$data/aruco/singlemarkersoriginal.jpg")
echo "$out"
n=$(grep -o '"marker_id"' <<<"$out" | wc -l)
((n >= 6)) || { echo "FAIL: $n markers read from the photo of six" >&2; exit 1; }
