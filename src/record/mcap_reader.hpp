// SPDX-License-Identifier: Apache-2.0
// Reading a recording back (the MCAP C++ library's reader): each message of one topic in log-time order.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd::record {

/// Calls `each` with every message of `topic` in `path`, in log-time order. An error names the file and what
/// was wrong with it (not MCAP, cut short past its last chunk, a bad CRC).
[[nodiscard]] Status read_topic(const std::string& path, std::string_view topic,
                                const std::function<void(TimeNs stamp_ns, std::string_view data)>& each);

/// Calls `each` with every message of the topics `wanted` says yes to, all in one log-time order (the
/// order the recorder wrote them in: each record at the time it was taken). Errors as read_topic's.
[[nodiscard]] Status read_messages(
    const std::string& path, const std::function<bool(std::string_view topic)>& wanted,
    const std::function<void(std::string_view topic, TimeNs stamp_ns, std::string_view data)>& each);

/// The key-value pairs of the metadata record `name` (the first one of that name); an error names the file
/// and says the record is missing.
[[nodiscard]] Result<std::map<std::string, std::string>> read_metadata(const std::string& path,
                                                                       const std::string& name);

/// Whether `path` starts with the MCAP magic.
bool is_mcap_file(const std::string& path);

}  // namespace followd::record
