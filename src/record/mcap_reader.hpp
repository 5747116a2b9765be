// SPDX-License-Identifier: Apache-2.0
// Reading a recording back (the MCAP C++ library's reader): each message of one topic in log-time order.
#pragma once

#include <functional>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd::record {

/// Calls `each` with every message of `topic` in `path`, in log-time order. An error names the file and what
/// was wrong with it (not MCAP, cut short past its last chunk, a bad CRC).
[[nodiscard]] Status read_topic(const std::string& path, std::string_view topic,
                                const std::function<void(TimeNs stamp_ns, std::string_view data)>& each);

/// Whether `path` starts with the MCAP magic.
bool is_mcap_file(const std::string& path);

}  // namespace followd::record
