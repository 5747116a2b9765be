// SPDX-License-Identifier: Apache-2.0
// Writes a file so that readers see the old content or the new, never a torn one: temp file, fsync, rename.
#pragma once

#include <string>
#include <string_view>

#include "core/result.hpp"

namespace followd {

[[nodiscard]] Status write_file_atomically(const std::string& path, std::string_view content);
[[nodiscard]] Result<std::string> read_file(const std::string& path,
                                            std::size_t max_bytes = 16 * 1024 * 1024);

}  // namespace followd
