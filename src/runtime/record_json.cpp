// SPDX-License-Identifier: Apache-2.0
// The replay's records: written by the recorder, read by `followd replay`.
#include "runtime/record_json.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "core/json.hpp"
#include "record/foxglove.hpp"

namespace followd::runtime {
namespace {

// Reading a message's fields: the first problem is kept, and names the field.
class Fields {
 public:
  explicit Fields(std::string_view json) {
    try {
      root_ = YAML::Load(std::string(json));
    } catch (const YAML::Exception& e) {
      problem_ = std::string("not JSON: ") + e.what();
    }
    if (problem_.empty() && !root_.IsMap()) problem_ = "not a JSON object";
  }
  const YAML::Node& root() const { return root_; }
  template <class T>
  T get(const YAML::Node& node, const char* name, const char* path, T fallback = T{}, bool optional = false) {
    if (!problem_.empty()) return fallback;
    const YAML::Node v = node && node.IsMap() ? node[name] : YAML::Node();  // a missing one is not a map
    if (!v) {
      if (!optional) problem_ = std::string(path) + ": missing";
      return fallback;
    }
    try {
      return v.as<T>();
    } catch (const YAML::Exception&) {
      problem_ =
          std::string(path) + ": '" + (v.IsScalar() ? v.Scalar() : std::string("...")) + "' is not valid";
      return fallback;
    }
  }
  void fail(const std::string& what) {
    if (problem_.empty()) problem_ = what;
  }
  bool ok() const { return problem_.empty(); }
  Error error(const char* kind) const {
    return make_error(Errc::kInvalidArgument, std::string(kind) + ": " + problem_);
  }

 private:
  YAML::Node root_;
  std::string problem_;
};

template <class E>
E enum_in(Fields& f, int v, int count, const char* path) {
  if (v < 0 || v >= count) f.fail(std::string(path) + ": " + std::to_string(v) + " is out of range");
  return static_cast<E>(v < 0 || v >= count ? 0 : v);
}

TimeNs stamp_of(Fields& f, const YAML::Node& n) {
  const YAML::Node t = n["timestamp"];
  const auto sec = f.get<std::int64_t>(t, "sec", "timestamp.sec");
  const auto nsec = f.get<std::int64_t>(t, "nsec", "timestamp.nsec");
  return sec * kNsPerSecond + nsec;
}

}  // namespace

std::string observation_json(const TargetObservation& o) {
  // 9 digits: every float reads back as it was (a replay compares detections exactly).
  JsonWriter w(9, 0, true);
  w.begin_object().key("timestamp");
  record::write_time(w, o.stamp_ns);
  w.field("camera", camera_key_name(o.camera))
      .field("detector", o.detector == DetectorKind::kAruco ? "aruco" : "ir")
      .field("frame_seq", o.frame_seq)
      .field("quality", static_cast<double>(o.quality));
  if (o.identity != kNoIdentity) w.field("identity", static_cast<std::int64_t>(o.identity));
  if (o.apex_dark) w.field("apex_dark", true);
  w.key("candidates").begin_array();
  for (std::size_t i = 0; i < o.count && i < kMaxCandidates; ++i) {
    const TargetCandidate& c = o.candidates[i];
    w.begin_object()
        .field("x_m", static_cast<double>(c.x_m))
        .field("y_m", static_cast<double>(c.y_m))
        .field("reprojection_px", static_cast<double>(c.reprojection_px))
        .end_object();
  }
  w.end_array().end_object();
  return w.take();
}

Result<TargetObservation> observation_from_json(std::string_view json) {
  Fields f(json);
  TargetObservation o;
  const YAML::Node& n = f.root();
  o.stamp_ns = stamp_of(f, n);
  const std::string camera = f.get<std::string>(n, "camera", "camera");
  if (f.ok() && camera != "front" && camera != "rear")
    f.fail("camera: '" + camera + "' is not front or rear");
  o.camera = camera == "rear" ? CameraId::kRear : CameraId::kFront;
  const std::string detector = f.get<std::string>(n, "detector", "detector");
  if (f.ok() && detector != "ir" && detector != "aruco")
    f.fail("detector: '" + detector + "' is not ir or aruco");
  o.detector = detector == "aruco" ? DetectorKind::kAruco : DetectorKind::kIrBeacon;
  o.frame_seq = f.get<std::uint64_t>(n, "frame_seq", "frame_seq");
  o.quality = static_cast<float>(f.get<double>(n, "quality", "quality"));
  o.identity = static_cast<std::int32_t>(f.get<std::int64_t>(n, "identity", "identity", kNoIdentity, true));
  o.apex_dark = f.get<bool>(n, "apex_dark", "apex_dark", false, true);
  const YAML::Node c = f.ok() ? n["candidates"] : YAML::Node();
  if (f.ok() && (!c || !c.IsSequence() || c.size() > kMaxCandidates))
    f.fail("candidates: expected a list of at most 4");
  for (std::size_t i = 0; f.ok() && i < c.size(); ++i) {
    TargetCandidate& k = o.candidates[i];
    k.x_m = static_cast<float>(f.get<double>(c[i], "x_m", "candidates[].x_m"));
    k.y_m = static_cast<float>(f.get<double>(c[i], "y_m", "candidates[].y_m"));
    k.reprojection_px =
        static_cast<float>(f.get<double>(c[i], "reprojection_px", "candidates[].reprojection_px"));
    o.count = static_cast<std::uint8_t>(i + 1);
  }
  if (!f.ok()) return f.error("an observation");
  return o;
}

std::string replay_tick_json(const TickSnapshot& s) {
  const TickReadings& r = s.in;
  JsonWriter w(17, 0, true);
  w.begin_object().field("seq", s.tick.seq).field("now_ns", r.now_ns).field("period_ns", r.period_ns);
  w.field("missed", r.missed).field("start_ns", r.start_ns).field("newest_frame_ns", r.newest_frame_ns);
  w.key("base")
      .begin_object()
      .field("stamp_ns", r.base.stamp_ns)
      .field("link", static_cast<int>(r.base.link));
  w.field("x_m", r.base.pose.x_m).field("y_m", r.base.pose.y_m).field("yaw_rad", r.base.pose.yaw_rad);
  w.field("bumper", static_cast<int>(r.base.bumper)).field("cliff", static_cast<int>(r.base.cliff));
  w.field("wheel_drop", static_cast<int>(r.base.wheel_drop))
      .field("battery", static_cast<int>(r.base.battery));
  w.field("odometry_breaks", r.base.odometry_discontinuities);
  w.end_object();
  if (r.has_imu) {
    w.key("imu").begin_object().field("stamp_ns", r.imu.stamp_ns);
    w.field("health", static_cast<int>(r.imu.health)).end_object();
  }
  if (r.has_lidar) {
    w.key("lidar").begin_object().field("stamp_ns", r.lidar.stamp_ns).field("valid", r.lidar.valid);
    w.field("range_m", r.lidar.range_m).end_object();
  }
  w.key("applied").begin_array();
  for (std::size_t i = 0; i < s.applied_count && i < s.applied.size(); ++i) {
    w.begin_array().value(static_cast<int>(s.applied[i].camera)).value(s.applied[i].frame_seq).end_array();
  }
  w.end_array();
  const TickRecord& t = s.tick;
  w.field("state", static_cast<int>(t.state)).field("reasons", t.safety_reasons);
  w.key("wanted").begin_array().value(t.wanted.v_mps).value(t.wanted.w_radps).end_array();
  w.key("command").begin_array().value(t.command.v_mps).value(t.command.w_radps).end_array();
  w.field("tracked", t.estimate.valid()).field("follow_hold_changes", t.follow_hold_changes);
  w.field("identity_switches", t.identity_switches);
  w.end_object();
  return w.take();
}

Result<RecordedTick> replay_tick_from_json(std::string_view json) {
  Fields f(json);
  RecordedTick t;
  const YAML::Node& n = f.root();
  TickReadings& r = t.in;
  t.seq = f.get<std::uint64_t>(n, "seq", "seq");
  r.now_ns = f.get<TimeNs>(n, "now_ns", "now_ns");
  r.period_ns = f.get<TimeNs>(n, "period_ns", "period_ns");
  r.missed = f.get<std::int64_t>(n, "missed", "missed");
  r.start_ns = f.get<TimeNs>(n, "start_ns", "start_ns");
  r.newest_frame_ns = f.get<TimeNs>(n, "newest_frame_ns", "newest_frame_ns");
  const YAML::Node b = f.ok() ? n["base"] : YAML::Node();
  if (f.ok() && (!b || !b.IsMap())) f.fail("base: missing");
  r.base.stamp_ns = f.get<TimeNs>(b, "stamp_ns", "base.stamp_ns");
  r.base.link = enum_in<kobuki::LinkState>(f, f.get<int>(b, "link", "base.link"), 5, "base.link");
  r.base.pose.x_m = f.get<double>(b, "x_m", "base.x_m");
  r.base.pose.y_m = f.get<double>(b, "y_m", "base.y_m");
  r.base.pose.yaw_rad = f.get<double>(b, "yaw_rad", "base.yaw_rad");
  r.base.bumper = static_cast<std::uint8_t>(f.get<int>(b, "bumper", "base.bumper"));
  r.base.cliff = static_cast<std::uint8_t>(f.get<int>(b, "cliff", "base.cliff"));
  r.base.wheel_drop = static_cast<std::uint8_t>(f.get<int>(b, "wheel_drop", "base.wheel_drop"));
  r.base.battery =
      enum_in<kobuki::BatteryLevel>(f, f.get<int>(b, "battery", "base.battery"), 3, "base.battery");
  r.base.odometry_discontinuities =
      f.get<std::uint64_t>(b, "odometry_breaks", "base.odometry_breaks", 0, true);
  if (const YAML::Node m = f.ok() ? n["imu"] : YAML::Node(); m) {
    r.has_imu = true;
    r.imu.stamp_ns = f.get<TimeNs>(m, "stamp_ns", "imu.stamp_ns");
    r.imu.health = enum_in<bno055::Health>(f, f.get<int>(m, "health", "imu.health"), 4, "imu.health");
  }
  if (const YAML::Node l = f.ok() ? n["lidar"] : YAML::Node(); l) {
    r.has_lidar = true;
    r.lidar.stamp_ns = f.get<TimeNs>(l, "stamp_ns", "lidar.stamp_ns");
    r.lidar.valid = f.get<bool>(l, "valid", "lidar.valid");
    r.lidar.range_m = f.get<double>(l, "range_m", "lidar.range_m");
  }
  const YAML::Node a = f.ok() ? n["applied"] : YAML::Node();
  if (f.ok() && (!a || !a.IsSequence())) f.fail("applied: expected a list");
  for (std::size_t i = 0; f.ok() && i < a.size(); ++i) {
    if (!a[i].IsSequence() || a[i].size() != 2) {
      f.fail("applied: expected [camera, frame_seq] pairs");
      break;
    }
    try {
      const int cam = a[i][0].as<int>();
      if (cam != 0 && cam != 1) f.fail("applied: camera " + std::to_string(cam) + " is not 0 or 1");
      t.applied.push_back({static_cast<CameraId>(cam == 1 ? 1 : 0), a[i][1].as<std::uint64_t>()});
    } catch (const YAML::Exception&) {
      f.fail("applied: expected [camera, frame_seq] pairs of numbers");
    }
  }
  t.state = enum_in<control::FollowerState>(f, f.get<int>(n, "state", "state"), 6, "state");
  t.safety_reasons = f.get<std::uint32_t>(n, "reasons", "reasons");
  auto pair = [&](const char* name, control::VelocityCommand& c) {
    const YAML::Node p = f.ok() ? n[name] : YAML::Node();
    if (!f.ok()) return;
    if (!p || !p.IsSequence() || p.size() != 2) return f.fail(std::string(name) + ": expected [v, w]");
    try {
      c.v_mps = p[0].as<double>();
      c.w_radps = p[1].as<double>();
    } catch (const YAML::Exception&) {
      f.fail(std::string(name) + ": expected two numbers");
    }
  };
  pair("wanted", t.wanted);
  pair("command", t.command);
  t.tracked = f.get<bool>(n, "tracked", "tracked", false, true);
  t.follow_hold_changes = f.get<std::uint32_t>(n, "follow_hold_changes", "follow_hold_changes", 0, true);
  t.identity_switches = f.get<std::uint64_t>(n, "identity_switches", "identity_switches", 0, true);
  if (f.ok() && !(r.period_ns >= 0 && r.now_ns >= r.start_ns)) f.fail("now_ns: before the loop's start");
  if (!f.ok()) return f.error("a tick");
  return t;
}

std::string replay_frame_json(CameraId camera, TimeNs stamp_ns, const FrameDetections& d) {
  JsonWriter m(6, 0, true);
  m.begin_object().field("camera", static_cast<int>(camera)).field("stamp_ns", stamp_ns);
  m.field("seq", d.sequence).field("after_tick", d.after_tick).field("found", static_cast<int>(d.count));
  m.end_object();
  return m.take();
}

Result<RecordedFrame> replay_frame_from_json(std::string_view json) {
  Fields f(json);
  RecordedFrame r;
  const YAML::Node& n = f.root();
  r.camera = enum_in<CameraId>(f, f.get<int>(n, "camera", "camera"), 2, "camera");
  r.stamp_ns = f.get<TimeNs>(n, "stamp_ns", "stamp_ns");
  r.seq = f.get<std::uint64_t>(n, "seq", "seq");
  r.after_tick = f.get<std::uint64_t>(n, "after_tick", "after_tick");
  r.found = f.get<int>(n, "found", "found");
  if (!f.ok()) return f.error("a frame's place");
  return r;
}

}  // namespace followd::runtime
