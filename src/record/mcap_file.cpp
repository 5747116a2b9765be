// SPDX-License-Identifier: Apache-2.0
// The MCAP writer; the library's implementation (writer and reader) is compiled once, here.
#define MCAP_IMPLEMENTATION
#include "record/mcap_file.hpp"

#include <mcap/reader.hpp>
#include <mcap/writer.hpp>

namespace followd::record {

struct McapFile::Impl {
  mcap::McapWriter writer;
  std::map<std::uint16_t, std::uint32_t> sequence;
  Status failed;
};

McapFile::McapFile() : impl_(std::make_unique<Impl>()) {}

McapFile::~McapFile() {
  if (open_) (void)close();
}

Status McapFile::open(const std::string& path, std::uint64_t chunk_bytes) {
  if (open_) (void)close();
  impl_ = std::make_unique<Impl>();
  mcap::McapWriterOptions options("");
  options.compression = mcap::Compression::None;
  options.chunkSize = chunk_bytes;
  options.library = "followd";
  const mcap::Status st = impl_->writer.open(path, options);
  if (!st.ok()) return Error{Errc::kIo, path + ": cannot create the recording: " + st.message};
  open_ = true;
  path_ = path;
  return {};
}

std::uint16_t McapFile::add_schema(std::string_view name, std::string_view json_schema) {
  mcap::Schema schema(name, "jsonschema", json_schema);
  impl_->writer.addSchema(schema);
  return schema.id;
}

std::uint16_t McapFile::add_channel(std::string_view topic, std::uint16_t schema_id) {
  mcap::Channel channel(topic, "json", schema_id);
  impl_->writer.addChannel(channel);
  return channel.id;
}

Status McapFile::write(std::uint16_t channel, TimeNs stamp_ns, std::string_view json) {
  if (!open_) return Error{Errc::kIo, "the recording is not open"};
  mcap::Message m;
  m.channelId = channel;
  m.sequence = impl_->sequence[channel]++;
  m.logTime = static_cast<mcap::Timestamp>(stamp_ns < 0 ? 0 : stamp_ns);
  m.publishTime = m.logTime;
  m.data = reinterpret_cast<const std::byte*>(json.data());
  m.dataSize = json.size();
  const mcap::Status st = impl_->writer.write(m);
  if (!st.ok()) {
    impl_->failed = Error{Errc::kIo, path_ + ": " + st.message};
    return impl_->failed;
  }
  return {};
}

Status McapFile::metadata(const std::string& name, const std::map<std::string, std::string>& entries) {
  if (!open_) return Error{Errc::kIo, "the recording is not open"};
  mcap::Metadata m;
  m.name = name;
  for (const auto& [k, v] : entries) m.metadata.emplace(k, v);
  const mcap::Status st = impl_->writer.write(m);
  if (!st.ok()) return Error{Errc::kIo, path_ + ": " + st.message};
  return {};
}

std::uint64_t McapFile::bytes_written() const {
  if (!open_) return 0;
  const mcap::IWritable* out = impl_->writer.dataSink();
  return out != nullptr ? out->size() : 0;
}

Status McapFile::close() {
  if (!open_) return {};
  impl_->writer.close();
  open_ = false;
  Status st = impl_->failed;
  impl_->failed = {};
  return st;
}

}  // namespace followd::record
