// SPDX-License-Identifier: Apache-2.0
// A small JSON writer for what followd writes (the status file, the sim report, telemetry lines): objects,
// arrays, escaped strings, numbers with a fixed number of significant digits, and non-finite numbers as null
// so that the output always parses. Names carry their unit (`range_m`, `v_mps`). Thread-bound.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace followd {

class JsonWriter {
 public:
  /// `precision`: significant digits of doubles; `indent`: spaces per level, 0 for one line; `compact`: one
  /// line without spaces after separators (log lines).
  explicit JsonWriter(int precision = 6, int indent = 0, bool compact = false);
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);
  JsonWriter& value(double v);
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(int v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(unsigned v) { return value(static_cast<std::uint64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& null();
  /// A double with a fixed number of decimals (times, positions in a log line).
  JsonWriter& fixed(double v, int decimals);
  /// Inserts already formatted JSON as one value.
  JsonWriter& raw(std::string_view json);
  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    return key(name).value(v);
  }
  const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }
  /// Empties the writer and keeps its buffer (for a writer reused line by line).
  void clear();

 private:
  void before_value();
  void newline();
  void open(char bracket);
  void close(char bracket);
  std::string out_;
  std::vector<bool> first_;  // per open container: no element yet
  bool after_key_ = false;
  int precision_;
  int indent_;
  bool compact_;
};

}  // namespace followd
