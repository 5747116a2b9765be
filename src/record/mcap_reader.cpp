// SPDX-License-Identifier: Apache-2.0
// The MCAP reader (its implementation comes with the writer's, in mcap_file.cpp).
#include "record/mcap_reader.hpp"

#include <array>
#include <fstream>
#include <limits>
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
  std::uint64_t delivered = 0;
  for (const mcap::MessageView& m : reader.readMessages(on_problem, options)) {
    ++delivered;
    each(m.channel ? std::string_view(m.channel->topic) : std::string_view(),
         static_cast<TimeNs>(m.message.logTime),
         std::string_view(reinterpret_cast<const char*>(m.message.data), m.message.dataSize));
  }
  if (delivered == 0 && !problem.empty()) {
    // No index to read in time order by (a file cut short has no summary): in file order, put back into time
    // order within a window wider than the writer's batches.
    constexpr TimeNs kReorderNs = 5 * kNsPerSecond;
    problem.clear();
    options.readOrder = mcap::ReadMessageOptions::ReadOrder::FileOrder;
    std::multimap<std::pair<TimeNs, std::uint64_t>, std::pair<std::string, std::string>> held;
    TimeNs newest = std::numeric_limits<TimeNs>::min();
    std::uint64_t n = 0;
    auto release = [&](TimeNs before) {
      while (!held.empty() && held.begin()->first.first < before) {
        const auto& [key, message] = *held.begin();
        each(message.first, key.first, message.second);
        held.erase(held.begin());
      }
    };
    for (const mcap::MessageView& m : reader.readMessages(on_problem, options)) {
      const auto t = static_cast<TimeNs>(m.message.logTime);
      held.emplace(std::pair{t, n++},
                   std::pair{m.channel ? m.channel->topic : std::string(),
                             std::string(reinterpret_cast<const char*>(m.message.data), m.message.dataSize)});
      newest = std::max(newest, t);
      release(newest - kReorderNs);
    }
    release(std::numeric_limits<TimeNs>::max());
    if (problem.empty() && !reader.footer())
      problem =
          "the file ends before its summary (cut short while written): read up to its last complete chunk";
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
