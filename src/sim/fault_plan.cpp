// SPDX-License-Identifier: Apache-2.0
// Fault plans.
#include "sim/fault_plan.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <map>

namespace followd::sim {
namespace {

struct KindInfo {
  FaultKind kind;
  const char* name;
  double default_duration_s;
  double default_probability;
};

constexpr std::array<KindInfo, kFaultKinds> kKinds = {{
    {FaultKind::kKobukiUnplug, "kobuki_unplug", 2.0, 1.0},
    {FaultKind::kKobukiSilence, "kobuki_silence", 1.0, 1.0},
    {FaultKind::kKobukiCorrupt, "kobuki_corrupt", 1.0, 0.02},
    {FaultKind::kBumper, "bumper", 0.5, 1.0},
    {FaultKind::kBatteryLow, "battery_low", 3.0, 1.0},
    {FaultKind::kBatteryDangerous, "battery_dangerous", 3.0, 1.0},
    {FaultKind::kI2cNak, "i2c_nak", 1.0, 1.0},
    {FaultKind::kI2cTimeout, "i2c_timeout", 1.0, 1.0},
    {FaultKind::kI2cFlips, "i2c_flips", 1.0, 0.02},
    {FaultKind::kI2cGone, "i2c_gone", 2.0, 1.0},
    {FaultKind::kLidarStuck, "lidar_stuck", 1.0, 1.0},
    {FaultKind::kCameraUnplug, "camera_unplug", 2.0, 1.0},
    {FaultKind::kCameraStall, "camera_stall", 2.0, 1.0},
    {FaultKind::kCameraCorrupt, "camera_corrupt", 1.0, 1.0},
    {FaultKind::kSighup, "sighup", 0.0, 1.0},
    {FaultKind::kSighupInvalid, "sighup_invalid", 0.0, 1.0},
    {FaultKind::kOcclusion, "occlusion", 1.5, 1.0},
}};

const KindInfo& info(FaultKind k) {
  return kKinds[static_cast<std::size_t>(k)];
}

// What a fault occupies: two faults of one resource may not overlap (the end of one would clear the other).
int resource(const FaultEvent& e) {
  switch (e.kind) {
    case FaultKind::kKobukiUnplug:
    case FaultKind::kKobukiSilence:
    case FaultKind::kKobukiCorrupt:
      return 0;
    case FaultKind::kBumper:
      return 1;
    case FaultKind::kBatteryLow:
    case FaultKind::kBatteryDangerous:
      return 2;
    case FaultKind::kI2cNak:
    case FaultKind::kI2cTimeout:
    case FaultKind::kI2cFlips:
    case FaultKind::kI2cGone:
      return e.chip == Chip::kImu ? 3 : 4;
    case FaultKind::kLidarStuck:
      return 4;
    case FaultKind::kCameraUnplug:
    case FaultKind::kCameraStall:
    case FaultKind::kCameraCorrupt:
      return e.camera == CameraId::kFront ? 5 : 6;
    case FaultKind::kSighup:
    case FaultKind::kSighupInvalid:
      return 7;
    case FaultKind::kOcclusion:
      return 8;
  }
  return 9;
}

constexpr double kMaxTimeS = 7 * 24 * 3600.0;  // as long as `followd sim --duration` goes

struct Reader {
  std::string file;
  std::string error;
  void fail(const YAML::Node& n, const std::string& key, const std::string& what) {
    if (!error.empty()) return;
    const YAML::Mark m = n.Mark();
    error = file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": " + key + ": " +
            what;
  }
  double number(const YAML::Node& map, const std::string& ctx, const char* key, double fallback, double lo,
                double hi) {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) {
      fail(n, ctx + key, "expected a number");
      return fallback;
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      char what[96];
      std::snprintf(what, sizeof what, "%g is out of range [%g, %g]", v, lo, hi);
      fail(n, ctx + key, what);
      return fallback;
    }
    return v;
  }
  std::string text(const YAML::Node& map, const std::string& ctx, const char* key) {
    const YAML::Node n = map[key];
    if (!n) return {};
    if (!n.IsScalar()) {
      fail(n, ctx + key, "expected a string");
      return {};
    }
    return n.Scalar();
  }
  void check_keys(const YAML::Node& map, const std::string& ctx, std::initializer_list<const char*> allowed) {
    for (const auto& kv : map) {
      const std::string k = kv.first.Scalar();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; })) {
        fail(kv.first, ctx + k, "unknown key");
      }
    }
  }

  /// One entry's kind, device and numbers (not its times).
  bool fault(const YAML::Node& n, const std::string& ctx, FaultEvent& e) {
    if (!n.IsMap()) {
      fail(n, ctx, "expected a mapping with kind");
      return false;
    }
    const std::string kind = text(n, ctx, "kind");
    const auto it =
        std::find_if(kKinds.begin(), kKinds.end(), [&](const KindInfo& k) { return kind == k.name; });
    if (it == kKinds.end()) {
      std::string names;
      for (const KindInfo& k : kKinds) {
        if (!names.empty()) names += ", ";
        names += k.name;
      }
      fail(n["kind"] ? n["kind"] : n, ctx + "kind",
           (kind.empty() ? "missing" : "unknown kind '" + kind + "'") + "; expected one of " + names);
      return false;
    }
    e.kind = it->kind;
    e.duration_s = number(n, ctx, "duration_s", it->default_duration_s, 0, 600);
    if ((e.kind == FaultKind::kSighup || e.kind == FaultKind::kSighupInvalid) && e.duration_s != 0) {
      fail(n["duration_s"], ctx + "duration_s", "a reload is an instant: no duration");
    }
    if (e.kind != FaultKind::kSighup && e.kind != FaultKind::kSighupInvalid && e.duration_s <= 0) {
      fail(n["duration_s"], ctx + "duration_s", "must be more than 0");
    }
    e.probability = number(n, ctx, "probability", it->default_probability, 1e-6, 1);
    if (n["probability"] && e.kind != FaultKind::kKobukiCorrupt && e.kind != FaultKind::kI2cNak &&
        e.kind != FaultKind::kI2cFlips) {
      fail(n["probability"], ctx + "probability", std::string("not a parameter of ") + it->name);
    }
    const std::string device = text(n, ctx, "device");
    if (fault_needs_chip(e.kind)) {
      if (device == "imu") {
        e.chip = Chip::kImu;
      } else if (device == "lidar") {
        e.chip = Chip::kLidar;
      } else {
        fail(n["device"] ? n["device"] : n, ctx + "device",
             device.empty() ? "missing: expected imu or lidar" : "'" + device + "': expected imu or lidar");
      }
    } else if (n["device"]) {
      fail(n["device"], ctx + "device", std::string("not a parameter of ") + it->name);
    }
    const std::string camera = text(n, ctx, "camera");
    if (fault_needs_camera(e.kind)) {
      if (camera == "front") {
        e.camera = CameraId::kFront;
      } else if (camera == "rear") {
        e.camera = CameraId::kRear;
      } else {
        fail(n["camera"] ? n["camera"] : n, ctx + "camera",
             camera.empty() ? "missing: expected front or rear" : "'" + camera + "': expected front or rear");
      }
    } else if (n["camera"]) {
      fail(n["camera"], ctx + "camera", std::string("not a parameter of ") + it->name);
    }
    return error.empty();
  }
};

}  // namespace

const char* fault_kind_name(FaultKind k) {
  return info(k).name;
}

bool fault_needs_chip(FaultKind k) {
  return k == FaultKind::kI2cNak || k == FaultKind::kI2cTimeout || k == FaultKind::kI2cFlips ||
         k == FaultKind::kI2cGone;
}

bool fault_needs_camera(FaultKind k) {
  return k == FaultKind::kCameraUnplug || k == FaultKind::kCameraStall || k == FaultKind::kCameraCorrupt;
}

std::string FaultEvent::label() const {
  std::string s = fault_kind_name(kind);
  if (fault_needs_chip(kind)) s += chip == Chip::kImu ? " imu" : " lidar";
  if (fault_needs_camera(kind)) s += std::string(" ") + camera_key_name(camera);
  return s;
}

Result<std::vector<FaultEvent>> parse_fault_plan(const YAML::Node& root_in, const std::string& file,
                                                 double until_s, bool in_scenario) {
  Reader r{file, {}};
  std::vector<FaultEvent> events;
  // Where each event came from, for the overlap error.
  std::vector<YAML::Node> origin;
  try {
    // A scenario's bare list is the plan's `faults:` (a fresh map: assigning to a node that refers to the
    // caller's would change the caller's document).
    YAML::Node wrapped(YAML::NodeType::Map);
    const bool bare = in_scenario && root_in.IsSequence();
    if (bare) wrapped["faults"] = root_in;
    const YAML::Node& root = bare ? wrapped : root_in;
    if (!root.IsMap()) return make_error(Errc::kInvalidArgument, file + ": a fault plan is a YAML mapping");
    r.check_keys(root, "", {"version", "faults", "cycle"});
    if (!in_scenario && r.text(root, "", "version") != "1") {
      r.fail(root["version"] ? root["version"] : root, "version", "must be 1");
    }
    const YAML::Node list = root["faults"];
    if (list && !list.IsSequence()) r.fail(list, "faults", "expected a list");
    for (std::size_t i = 0; list && list.IsSequence() && i < list.size(); ++i) {
      const YAML::Node n = list[i];
      const std::string ctx = "faults[" + std::to_string(i) + "].";
      FaultEvent e;
      if (!r.fault(n, ctx, e)) break;
      r.check_keys(
          n, ctx,
          {"kind", "at_s", "every_s", "from_s", "until_s", "duration_s", "probability", "device", "camera"});
      if (n["at_s"] && n["every_s"]) r.fail(n["every_s"], ctx + "every_s", "give at_s or every_s, not both");
      if (!n["at_s"] && !n["every_s"]) r.fail(n, ctx + "at_s", "missing: give at_s or every_s");
      if (n["at_s"]) {
        if (n["from_s"] || n["until_s"])
          r.fail(n["from_s"] ? n["from_s"] : n["until_s"], ctx + "from_s", "only with every_s");
        e.start_s = r.number(n, ctx, "at_s", 0, 0, kMaxTimeS);
        events.push_back(e);  // checked for overlaps whatever the run's length, kept if within it
        origin.push_back(n);
      } else if (n["every_s"]) {
        const double every = r.number(n, ctx, "every_s", 60, 0.1, kMaxTimeS);
        const double from = r.number(n, ctx, "from_s", 0, 0, kMaxTimeS);
        const double until = std::min(until_s, r.number(n, ctx, "until_s", kMaxTimeS, 0, kMaxTimeS));
        if (!r.error.empty()) break;
        for (double t = from; t <= until; t += every) {
          e.start_s = t;
          events.push_back(e);
          origin.push_back(n);
        }
      }
    }
    const YAML::Node cycle = root["cycle"];
    if (cycle && r.error.empty()) {
      if (!cycle.IsMap()) {
        r.fail(cycle, "cycle", "expected every_s, from_s and faults");
      } else {
        r.check_keys(cycle, "cycle.", {"every_s", "from_s", "until_s", "faults"});
        const double every = r.number(cycle, "cycle.", "every_s", 60, 0.1, kMaxTimeS);
        const double from = r.number(cycle, "cycle.", "from_s", 0, 0, kMaxTimeS);
        const double until = std::min(until_s, r.number(cycle, "cycle.", "until_s", kMaxTimeS, 0, kMaxTimeS));
        const YAML::Node faults = cycle["faults"];
        std::vector<FaultEvent> kinds;
        if (!faults || !faults.IsSequence() || faults.size() == 0) {
          r.fail(faults ? faults : cycle, "cycle.faults", "expected a list of faults");
        }
        for (std::size_t i = 0; r.error.empty() && i < faults.size(); ++i) {
          const std::string ctx = "cycle.faults[" + std::to_string(i) + "].";
          FaultEvent e;
          if (!r.fault(faults[i], ctx, e)) break;
          r.check_keys(faults[i], ctx, {"kind", "duration_s", "probability", "device", "camera"});
          if (e.duration_s >= every)
            r.fail(faults[i]["duration_s"], ctx + "duration_s", "longer than cycle.every_s");
          kinds.push_back(e);
        }
        for (std::size_t k = 0; r.error.empty() && !kinds.empty(); ++k) {
          const double t = from + static_cast<double>(k) * every;
          if (t > until) break;
          FaultEvent e = kinds[k % kinds.size()];
          e.start_s = t;
          events.push_back(e);
          origin.push_back(faults[k % kinds.size()]);
        }
      }
    }
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kInvalidArgument, file + ":" + std::to_string(e.mark.line + 1) + ":" +
                                                  std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!r.error.empty()) return make_error(Errc::kInvalidArgument, r.error);
  std::vector<std::size_t> order(events.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return events[a].start_s < events[b].start_s; });
  std::vector<FaultEvent> sorted;
  std::map<int, std::size_t> last;  // resource → index in `order` of its latest fault
  for (std::size_t i = 0; i < order.size(); ++i) {
    const FaultEvent& e = events[order[i]];
    const auto it = last.find(resource(e));
    if (it != last.end()) {
      const FaultEvent& prev = events[order[it->second]];
      // A fault must end (and leave a moment to recover) before the next of its device starts.
      if (e.start_s < prev.end_s() + 0.5) {
        char what[200];
        std::snprintf(what, sizeof what,
                      "%s at %.1f s overlaps %s at %.1f s (lasting %.1f s) on the same device",
                      e.label().c_str(), e.start_s, prev.label().c_str(), prev.start_s, prev.duration_s);
        r.fail(origin[order[i]], "faults", what);
        return make_error(Errc::kInvalidArgument, r.error);
      }
    }
    last[resource(e)] = i;
    if (e.start_s <= until_s) sorted.push_back(e);
  }
  return sorted;
}

Result<std::vector<FaultEvent>> load_fault_plan(const std::string& path, double until_s) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return make_error(Errc::kInvalidArgument, path + ": cannot read the fault plan");
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kInvalidArgument, path + ":" + std::to_string(e.mark.line + 1) + ":" +
                                                  std::to_string(e.mark.column + 1) +
                                                  ": YAML syntax error: " + e.msg);
  }
  return parse_fault_plan(root, path, until_s);
}

}  // namespace followd::sim
