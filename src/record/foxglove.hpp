// SPDX-License-Identifier: Apache-2.0
// Foxglove's well-known message types as JSON (the encoding MCAP viewers read with no plugin): each type's
// JSON schema, named as the tools expect (foxglove.CompressedImage, ...), and writers of their messages.
// The schemas here are followd's own statement of the fields it writes; the tests check the messages
// against Foxglove's published schemas.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/json.hpp"
#include "core/time.hpp"

namespace followd::record {

/// Standard base64 (RFC 4648, with padding), appended to `out`.
void append_base64(const std::uint8_t* data, std::size_t size, std::string& out);
/// Its inverse; false (and `out` undefined) for text that is not padded base64.
bool decode_base64(std::string_view text, std::vector<std::uint8_t>& out);

namespace schema {
extern const char* const kCompressedImage;   // foxglove.CompressedImage
extern const char* const kFrameTransforms;   // foxglove.FrameTransforms
extern const char* const kSceneUpdate;       // foxglove.SceneUpdate
extern const char* const kLog;               // foxglove.Log
extern const char* const kImageAnnotations;  // foxglove.ImageAnnotations
}  // namespace schema

/// {"sec": ..., "nsec": ...} of a time in nanoseconds (negative times clamp to 0).
void write_time(JsonWriter& w, TimeNs t_ns);
/// One FrameTransform: a planar pose (x, y, yaw) lifted by z, or a full rotation as a quaternion.
void write_transform(JsonWriter& w, TimeNs t_ns, std::string_view parent, std::string_view child, double x,
                     double y, double z, double qx, double qy, double qz, double qw);

/// Foxglove's log levels.
enum class LogLevel : std::uint8_t { kDebug = 1, kInfo = 2, kWarning = 3, kError = 4, kFatal = 5 };

struct Rgba {
  double r = 0, g = 0, b = 0, a = 1;
};

/// A SceneEntity being written: open it, add primitives, close it.
class SceneEntityWriter {
 public:
  SceneEntityWriter(JsonWriter& w, TimeNs t_ns, std::string_view frame_id, std::string_view id,
                    double lifetime_s);
  void sphere(double x, double y, double z, double diameter, const Rgba& c);
  void cylinder(double x, double y, double z, double diameter, double height, const Rgba& c);
  void text(double x, double y, double z, std::string_view text, double font_size, const Rgba& c);
  /// A polyline through `points` (x, y pairs) at height z; `loop`: closed.
  void line(const double* xy, std::size_t points, double z, double thickness, bool loop, const Rgba& c);
  void close();

 private:
  JsonWriter& w_;
  JsonWriter spheres_, cylinders_, texts_, lines_;  // the primitives' arrays, joined at close
  bool closed_ = false;
};

}  // namespace followd::record
