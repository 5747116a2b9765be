#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The Kobuki's USB adapter pulled out and put back (QEMU device_del / device_add): the daemon reports the base
# link down with zero commanded, and takes it up again under whatever name the kernel gave the port.
source "$(dirname "$0")/lib.sh"
link() { status kobuki.link; }
# Up before the unplug (under TCG the emulated serial path drops the link for 100 ms now and then).
link_up() { [[ $(link) == up ]]; }
wait_until 15 "the Kobuki link up before the unplug" link_up >/dev/null
before=$(in_box readlink -f /dev/kobuki)
note "usb: before: /dev/kobuki -> $before"
box unplug
down() { [[ $(link) != up ]]; }
took=$(wait_until 10 "the link reported down" down)
note "usb: link $(link) ${took} s after the unplug; command v $(status command.v_mps) m/s, w $(status command.w_radps) rad/s"
[[ $(status command.v_mps) == 0 && $(status command.w_radps) == 0 ]] || fail "a command with the base gone"
in_box test ! -e /dev/kobuki || fail "/dev/kobuki still there with the adapter out"
# Another FTDI adapter comes in while the Kobuki's is out and takes the first free name, so that the
# Kobuki's comes back under another one; the rule must not take the other adapter for the Kobuki.
box plug-other
other_up() { in_box 'ls /sys/bus/usb-serial/devices/ | grep -q ttyUSB'; }
wait_until 20 "the other adapter's port" other_up >/dev/null
sleep 2
in_box test ! -e /dev/kobuki || fail "/dev/kobuki names an adapter that is not the Kobuki's"
active || fail "followd did not stay up without its base"
box plug
up() { [[ $(link) == up ]]; }
took=$(wait_until 30 "the link up again" up)
after=$(in_box readlink -f /dev/kobuki)
note "usb: link up ${took} s after the plug; /dev/kobuki -> $after; reconnects $(status kobuki.reconnects)"
[[ "$after" != "$before" ]] || fail "the adapter came back under its old name $before: the check did not check a new one"
box unplug-other
in_box journalctl -u followd.service --no-pager -o cat | grep -i 'kobuki' | tail -n 6
