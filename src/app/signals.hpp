// SPDX-License-Identifier: Apache-2.0
// Termination and reload signals taken synchronously with sigtimedwait, so no handler runs on a random
// thread.
#pragma once

namespace followd::app {

/// Blocks SIGINT, SIGTERM and SIGHUP in this thread and every thread started after it.
void block_termination_signals();
/// Waits up to `timeout_ms` (-1 = forever) for one of them; returns the signal or 0 on timeout.
int wait_for_termination_signal(int timeout_ms);

}  // namespace followd::app
