#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The Kobuki's USB adapter pulled out and put back (QEMU device_del / device_add): the daemon reports the base
# link down with zero commanded, and takes it up again under whatever name the kernel gave the port.
source "$(dirname "$0")/lib.sh"
link() { status kobuki.link; }
[[ $(link) == up ]] || fail "the Kobuki link is not up before the unplug ($(link))"
before=$(in_box readlink -f /dev/kobuki)
note "before: /dev/kobuki -> $before"
# Something else holds the old port open through the unplug, so that the kernel cannot give its name out
# again: the adapter comes back under another one, as it does on a robot when a terminal still has it open.
in_box "setsid sh -c 'exec 3<$before; exec sleep 40' </dev/null >/dev/null 2>&1 & sleep 1
  for p in \$(pgrep -x sleep); do ls -l /proc/\$p/fd | grep -q '$before' && exit 0; done; exit 1" ||
  fail "could not hold $before open"
box unplug
down() { [[ $(link) != up ]]; }
took=$(wait_until 10 "the link reported down" down)
note "link $(link) ${took} s after the unplug; command v $(status command.v_mps) m/s, w $(status command.w_radps) rad/s"
[[ $(status command.v_mps) == 0 && $(status command.w_radps) == 0 ]] || fail "a command with the base gone"
in_box test ! -e /dev/kobuki || fail "/dev/kobuki still there with the adapter out"
sleep 2
active || fail "followd did not stay up without its base"
box plug
up() { [[ $(link) == up ]]; }
took=$(wait_until 30 "the link up again" up)
after=$(in_box readlink -f /dev/kobuki)
note "link up ${took} s after the plug; /dev/kobuki -> $after; reconnects $(status kobuki.reconnects)"
[[ "$after" != "$before" ]] || fail "the adapter came back under its old name $before: the check did not check a new one"
in_box "pkill -x sleep || true"
in_box journalctl -u followd.service --no-pager -o cat | grep -i 'kobuki' | tail -n 6
