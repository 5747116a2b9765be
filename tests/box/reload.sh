#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `systemctl reload followd` takes a changed tunable (the status file's config revision moves); a broken
# configuration is refused with its file, line and key in the journal, and the running one stays.
source "$(dirname "$0")/lib.sh"
rev0=$(status config.revision)
dropin=/etc/followd/followd.yaml.d/90-box-check.yaml
trap 'in_box "rm -f $dropin && systemctl reload followd.service" || true' EXIT
in_box "printf 'version: 1\nfollower:\n  standoff_m: 1.1\n' >$dropin"
in_box systemctl reload followd.service
moved() { [[ $(status config.revision) != "$rev0" ]]; }
took=$(wait_until 10 "the config revision to move after a reload" moved)
note "reload: reload taken in ${took} s: revision $rev0 -> $(status config.revision)"
rev1=$(status config.revision)
since=$(in_box date +%s)
in_box "printf 'version: 1\nfollower:\n  standoff_m: 9.5\n' >$dropin"
in_box systemctl reload followd.service
sleep 3
active || fail "followd is not active after a broken reload"
[[ $(status config.revision) == "$rev1" ]] || fail "the broken config was taken (revision $(status config.revision))"
journal=$(in_box journalctl -u followd.service --since "@$since" --no-pager -o cat)
echo "$journal"
grep -q "90-box-check.yaml:3" <<<"$journal" || fail "the journal does not name the file and line"
grep -q "follower.standoff_m" <<<"$journal" || fail "the journal does not name the key"
