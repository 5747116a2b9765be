// SPDX-License-Identifier: Apache-2.0
// The MCAP reader (its implementation comes with the writer's, in mcap_file.cpp).
#include "record/mcap_reader.hpp"

#include <array>
#include <fstream>
#include <mcap/reader.hpp>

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
  mcap::McapReader reader;
  if (const mcap::Status st = reader.open(path); !st.ok()) {
    return Error{Errc::kIo, path + ": not a readable recording: " + st.message};
  }
  std::string problem;
  const auto on_problem = [&](const mcap::Status& st) {
    if (problem.empty()) problem = st.message;
  };
  mcap::ReadMessageOptions options;
  options.topicFilter = [&](std::string_view t) { return t == topic; };
  options.readOrder = mcap::ReadMessageOptions::ReadOrder::LogTimeOrder;
  for (const mcap::MessageView& m : reader.readMessages(on_problem, options)) {
    each(static_cast<TimeNs>(m.message.logTime),
         std::string_view(reinterpret_cast<const char*>(m.message.data), m.message.dataSize));
  }
  reader.close();
  if (!problem.empty()) return Error{Errc::kInvalidArgument, path + ": " + problem};
  return {};
}

}  // namespace followd::record
