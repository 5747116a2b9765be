// SPDX-License-Identifier: Apache-2.0
// An MCAP file being written (the MCAP C++ library behind a narrow interface): JSON-schema'd channels of JSON
// messages, metadata, and chunks of `chunk_bytes` with their CRCs, indexed at close. A file cut short (the
// process killed) reads up to its last complete chunk. Not thread-safe: one writer thread owns it.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd::record {

class McapFile {
 public:
  McapFile();
  ~McapFile();
  McapFile(const McapFile&) = delete;
  McapFile& operator=(const McapFile&) = delete;
  /// Creates (truncates) `path`; an error names it.
  [[nodiscard]] Status open(const std::string& path, std::uint64_t chunk_bytes = 1 << 20);
  bool is_open() const { return open_; }
  /// A JSON schema (jsonschema encoding) by name, e.g. foxglove.CompressedImage; returns its id.
  std::uint16_t add_schema(std::string_view name, std::string_view json_schema);
  /// A channel of JSON messages on `topic`; returns its id.
  std::uint16_t add_channel(std::string_view topic, std::uint16_t schema_id);
  /// One message, stamped with its capture time (log and publish time alike).
  [[nodiscard]] Status write(std::uint16_t channel, TimeNs stamp_ns, std::string_view json);
  [[nodiscard]] Status metadata(const std::string& name, const std::map<std::string, std::string>& entries);
  /// Writes the summary (indexes, statistics) and closes; false when an earlier write failed.
  [[nodiscard]] Status close();
  std::uint64_t bytes_written() const;
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool open_ = false;
  std::string path_;
};

}  // namespace followd::record
