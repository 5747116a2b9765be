// SPDX-License-Identifier: Apache-2.0
// Foxglove's message types in JSON.
#include "record/foxglove.hpp"

#include <algorithm>

namespace followd::record {

void append_base64(const std::uint8_t* data, std::size_t size, std::string& out) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out.reserve(out.size() + (size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const std::uint32_t v = (std::uint32_t{data[i]} << 16) | (std::uint32_t{data[i + 1]} << 8) | data[i + 2];
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += kDigits[v & 63];
  }
  if (i < size) {
    std::uint32_t v = std::uint32_t{data[i]} << 16;
    if (i + 1 < size) v |= std::uint32_t{data[i + 1]} << 8;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < size ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
}

bool decode_base64(std::string_view text, std::vector<std::uint8_t>& out) {
  out.clear();
  if (text.size() % 4 != 0) return false;
  out.reserve(text.size() / 4 * 3);
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const int pad = last ? (text[i + 3] == '=' ? (text[i + 2] == '=' ? 2 : 1) : 0) : 0;
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const int d = k >= 4 - static_cast<std::size_t>(pad) ? 0 : value(text[i + k]);
      if (d < 0) return false;
      v = v << 6 | static_cast<std::uint32_t>(d);
    }
    out.push_back(static_cast<std::uint8_t>(v >> 16));
    if (pad < 2) out.push_back(static_cast<std::uint8_t>(v >> 8 & 0xff));
    if (pad < 1) out.push_back(static_cast<std::uint8_t>(v & 0xff));
  }
  return true;
}

namespace schema {
// The fields followd writes, with their types.
#define FOLLOWD_TIME R"({"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}})"
#define FOLLOWD_VEC3 \
  R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})"
#define FOLLOWD_QUAT                                                                                     \
  R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},)" \
  R"("w":{"type":"number"}}})"
#define FOLLOWD_POSE \
  R"({"type":"object","properties":{"position":)" FOLLOWD_VEC3 R"(,"orientation":)" FOLLOWD_QUAT "}}"
#define FOLLOWD_COLOR                                                                                    \
  R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},)" \
  R"("a":{"type":"number"}}})"

const char* const kCompressedImage =
    R"({"title":"foxglove.CompressedImage","type":"object","properties":{"timestamp":)" FOLLOWD_TIME
    R"(,"frame_id":{"type":"string"},"data":{"type":"string","contentEncoding":"base64"},)"
    R"("format":{"type":"string"}}})";

const char* const kFrameTransforms =
    R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array",)"
    R"("items":{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":)" FOLLOWD_TIME
    R"(,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":)" FOLLOWD_VEC3
    R"(,"rotation":)" FOLLOWD_QUAT R"(}}}}})";

const char* const kSceneUpdate =
    R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},)"
    R"("entities":{"type":"array","items":{"title":"foxglove.SceneEntity","type":"object","properties":{)"
    R"("timestamp":)" FOLLOWD_TIME
    R"(,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":)" FOLLOWD_TIME
    R"(,"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},"arrows":{"type":"array"},)"
    R"("cubes":{"type":"array"},"spheres":{"type":"array","items":{"type":"object","properties":{"pose":)" FOLLOWD_POSE
    R"(,"size":)" FOLLOWD_VEC3 R"(,"color":)" FOLLOWD_COLOR
    R"(}}},"cylinders":{"type":"array","items":{"type":"object","properties":{"pose":)" FOLLOWD_POSE
    R"(,"size":)" FOLLOWD_VEC3
    R"(,"bottom_scale":{"type":"number"},"top_scale":{"type":"number"},"color":)" FOLLOWD_COLOR
    R"(}}},"lines":{"type":"array","items":{"type":"object","properties":{"type":{"type":"integer"},"pose":)" FOLLOWD_POSE
    R"(,"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":)" FOLLOWD_VEC3
    R"(},"color":)" FOLLOWD_COLOR R"(,"colors":{"type":"array"},"indices":{"type":"array"}}}},)"
    R"("triangles":{"type":"array"},"texts":{"type":"array","items":{"type":"object","properties":{"pose":)" FOLLOWD_POSE
    R"(,"billboard":{"type":"boolean"},"font_size":{"type":"number"},"scale_invariant":{"type":"boolean"},)"
    R"("color":)" FOLLOWD_COLOR R"(,"text":{"type":"string"}}}},"models":{"type":"array"}}}}}})";

const char* const kLog =
    R"({"title":"foxglove.Log","type":"object","properties":{"timestamp":)" FOLLOWD_TIME
    R"(,"level":{"type":"integer"},"message":{"type":"string"},"name":{"type":"string"},)"
    R"("file":{"type":"string"},"line":{"type":"integer"}}})";

const char* const kImageAnnotations =
    R"({"title":"foxglove.ImageAnnotations","type":"object","properties":{"circles":{"type":"array"},)"
    R"("points":{"type":"array","items":{"type":"object","properties":{"timestamp":)" FOLLOWD_TIME
    R"(,"type":{"type":"integer"},"points":{"type":"array","items":{"type":"object","properties":{)"
    R"("x":{"type":"number"},"y":{"type":"number"}}}},"outline_color":)" FOLLOWD_COLOR
    R"(,"outline_colors":{"type":"array"},"fill_color":)" FOLLOWD_COLOR
    R"(,"thickness":{"type":"number"}}}},)"
    R"("texts":{"type":"array","items":{"type":"object","properties":{"timestamp":)" FOLLOWD_TIME
    R"(,"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"}}},)"
    R"("text":{"type":"string"},"font_size":{"type":"number"},"text_color":)" FOLLOWD_COLOR
    R"(,"background_color":)" FOLLOWD_COLOR R"(}}}}})";

#undef FOLLOWD_TIME
#undef FOLLOWD_VEC3
#undef FOLLOWD_QUAT
#undef FOLLOWD_POSE
#undef FOLLOWD_COLOR
}  // namespace schema

void write_time(JsonWriter& w, TimeNs t_ns) {
  const TimeNs t = std::max<TimeNs>(0, t_ns);
  w.begin_object()
      .field("sec", static_cast<std::int64_t>(t / kNsPerSecond))
      .field("nsec", static_cast<std::int64_t>(t % kNsPerSecond))
      .end_object();
}

namespace {
void write_vec3(JsonWriter& w, double x, double y, double z) {
  w.begin_object().field("x", x).field("y", y).field("z", z).end_object();
}
void write_pose(JsonWriter& w, double x, double y, double z) {
  w.begin_object().key("position");
  write_vec3(w, x, y, z);
  w.key("orientation").begin_object().field("x", 0.0).field("y", 0.0).field("z", 0.0).field("w", 1.0);
  w.end_object().end_object();
}
void write_color(JsonWriter& w, const Rgba& c) {
  w.begin_object().field("r", c.r).field("g", c.g).field("b", c.b).field("a", c.a).end_object();
}
}  // namespace

void write_transform(JsonWriter& w, TimeNs t_ns, std::string_view parent, std::string_view child, double x,
                     double y, double z, double qx, double qy, double qz, double qw) {
  w.begin_object().key("timestamp");
  write_time(w, t_ns);
  w.field("parent_frame_id", parent).field("child_frame_id", child).key("translation");
  write_vec3(w, x, y, z);
  w.key("rotation").begin_object().field("x", qx).field("y", qy).field("z", qz).field("w", qw).end_object();
  w.end_object();
}

SceneEntityWriter::SceneEntityWriter(JsonWriter& w, TimeNs t_ns, std::string_view frame_id,
                                     std::string_view id, double lifetime_s)
    : w_(w), spheres_(6, 0, true), cylinders_(6, 0, true), texts_(6, 0, true), lines_(6, 0, true) {
  w_.begin_object().key("timestamp");
  write_time(w_, t_ns);
  w_.field("frame_id", frame_id).field("id", id).key("lifetime");
  write_time(w_, static_cast<TimeNs>(lifetime_s * 1e9));
  w_.field("frame_locked", false);
  w_.key("metadata").begin_array().end_array();
  w_.key("arrows").begin_array().end_array();
  w_.key("cubes").begin_array().end_array();
  w_.key("triangles").begin_array().end_array();
  w_.key("models").begin_array().end_array();
  for (JsonWriter* a : {&spheres_, &cylinders_, &texts_, &lines_}) a->begin_array();
}

void SceneEntityWriter::sphere(double x, double y, double z, double diameter, const Rgba& c) {
  spheres_.begin_object().key("pose");
  write_pose(spheres_, x, y, z);
  spheres_.key("size");
  write_vec3(spheres_, diameter, diameter, diameter);
  spheres_.key("color");
  write_color(spheres_, c);
  spheres_.end_object();
}

void SceneEntityWriter::cylinder(double x, double y, double z, double diameter, double height,
                                 const Rgba& c) {
  cylinders_.begin_object().key("pose");
  write_pose(cylinders_, x, y, z + height / 2);
  cylinders_.key("size");
  write_vec3(cylinders_, diameter, diameter, height);
  cylinders_.field("bottom_scale", 1.0).field("top_scale", 1.0).key("color");
  write_color(cylinders_, c);
  cylinders_.end_object();
}

void SceneEntityWriter::text(double x, double y, double z, std::string_view text, double font_size,
                             const Rgba& c) {
  texts_.begin_object().key("pose");
  write_pose(texts_, x, y, z);
  texts_.field("billboard", true).field("font_size", font_size).field("scale_invariant", true).key("color");
  write_color(texts_, c);
  texts_.field("text", text).end_object();
}

void SceneEntityWriter::line(const double* xy, std::size_t points, double z, double thickness, bool loop,
                             const Rgba& c) {
  lines_.begin_object().field("type", loop ? 1 : 0).key("pose");
  write_pose(lines_, 0, 0, 0);
  lines_.field("thickness", thickness).field("scale_invariant", false).key("points").begin_array();
  for (std::size_t i = 0; i < points; ++i) write_vec3(lines_, xy[2 * i], xy[2 * i + 1], z);
  lines_.end_array().key("color");
  write_color(lines_, c);
  lines_.key("colors").begin_array().end_array().key("indices").begin_array().end_array();
  lines_.end_object();
}

void SceneEntityWriter::close() {
  if (closed_) return;
  closed_ = true;
  for (JsonWriter* a : {&spheres_, &cylinders_, &texts_, &lines_}) a->end_array();
  w_.key("spheres").raw(spheres_.str());
  w_.key("cylinders").raw(cylinders_.str());
  w_.key("texts").raw(texts_.str());
  w_.key("lines").raw(lines_.str());
  w_.end_object();
}

}  // namespace followd::record
