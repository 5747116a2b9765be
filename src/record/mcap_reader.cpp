// SPDX-License-Identifier: Apache-2.0
// The MCAP reader (its implementation comes with the writer's, in mcap_file.cpp).
#include "record/mcap_reader.hpp"

#include <array>
#include <fstream>
#include <mcap/reader.hpp>
#include <optional>

namespace followd::record {

bool is_mcap_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> magic{};
  if (!in.read(magic.data(), magic.size())) return false;
  static constexpr std::array<char, 8> kMagic = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  return magic == kMagic;
}

Status read_topic(const std::string& path, std::string_view topic,
                  const std::function<void(TimeNs stamp_ns, std::string_view data)>& each) {
  return read_messages(
      path, [&](std::string_view t) { return t == topic; },
      [&](std::string_view, TimeNs stamp_ns, std::string_view data) { each(stamp_ns, data); });
}

Status read_messages(
    const std::string& path, const std::function<bool(std::string_view topic)>& wanted,
    const std::function<void(std::string_view topic, TimeNs stamp_ns, std::string_view data)>& each) {
  mcap::McapReader reader;
  if (const mcap::Status st = reader.open(path); !st.ok()) {
    return Error{Errc::kIo, path + ": not a readable recording: " + st.message};
  }
  std::string problem;
  const auto on_problem = [&](const mcap::Status& st) {
    if (problem.empty()) problem = st.message;
  };
  mcap::ReadMessageOptions options;
  options.topicFilter = [&](std::string_view t) { return wanted(t); };
  options.readOrder = mcap::ReadMessageOptions::ReadOrder::LogTimeOrder;
  for (const mcap::MessageView& m : reader.readMessages(on_problem, options)) {
    each(m.channel ? std::string_view(m.channel->topic) : std::string_view(),
         static_cast<TimeNs>(m.message.logTime),
         std::string_view(reinterpret_cast<const char*>(m.message.data), m.message.dataSize));
  }
  reader.close();
  if (!problem.empty()) return Error{Errc::kInvalidArgument, path + ": " + problem};
  return {};
}

Result<std::map<std::string, std::string>> read_metadata(const std::string& path, const std::string& name) {
  mcap::McapReader reader;
  if (const mcap::Status st = reader.open(path); !st.ok()) {
    return Error{Errc::kIo, path + ": not a readable recording: " + st.message};
  }
  // The recorder writes its metadata ahead of the first chunk: a scan from the start finds it at once, in a
  // whole file or in one cut short.
  std::optional<std::map<std::string, std::string>> found;
  mcap::TypedRecordReader records(*reader.dataSource(), sizeof(mcap::Magic));
  records.onMetadata = [&](const mcap::Metadata& m, mcap::ByteOffset) {
    if (!found && m.name == name) found.emplace(m.metadata.begin(), m.metadata.end());
  };
  while (!found && records.next()) {
  }
  if (!found) return Error{Errc::kInvalidArgument, path + ": no '" + name + "' metadata in the recording"};
  return *found;
}

}  // namespace followd::record
