// SPDX-License-Identifier: Apache-2.0
// Scenario files and the person's trajectory.
#include "sim/scenario.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sim/world.hpp"

namespace followd::sim {
namespace {

constexpr double kPersonAccelMps2 = 1.0;  // people take a moment to reach their pace and to stop
constexpr double kWorldM = 500.0;         // how far from the origin a scenario may place anything

struct Reader {
  std::string file;
  std::string error;
  std::string where(const YAML::Node& n, const std::string& key) const {
    const YAML::Mark m = n.Mark();
    return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": " + key + ": ";
  }
  double number(const YAML::Node& parent, const std::string& key, double fallback, double lo, double hi) {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v) || v < lo || v > hi) {
        char range[96];
        std::snprintf(range, sizeof range, "%g is out of range [%g, %g]", v, lo, hi);
        fail(n, key, range);
        return fallback;
      }
      return v;
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a number");
      return fallback;
    }
  }
  long long integer(const YAML::Node& parent, const std::string& key, long long fallback, long long lo,
                    long long hi) {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    try {
      const long long v = n.as<long long>();
      if (v < lo || v > hi) {
        fail(n, key,
             std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return fallback;
      }
      return v;
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a whole number");
      return fallback;
    }
  }
  std::pair<double, double> point(const YAML::Node& parent, const std::string& key) {
    const YAML::Node n = parent[key];
    if (!n || !n.IsSequence() || n.size() != 2) {
      fail(n ? n : parent, key, "expected [x, y] in metres");
      return {0, 0};
    }
    try {
      const double x = n[0].as<double>(), y = n[1].as<double>();
      if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > kWorldM || std::abs(y) > kWorldM) {
        fail(n, key,
             "[x, y] must be finite and within " + std::to_string(static_cast<int>(kWorldM)) +
                 " m of the origin");
        return {0, 0};
      }
      return {x, y};
    } catch (const YAML::Exception&) {
      fail(n, key, "expected [x, y] in metres");
      return {0, 0};
    }
  }
  std::string text(const YAML::Node& parent, const std::string& key, const std::string& fallback) {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    if (!n.IsScalar()) {
      fail(n, key, "expected a string");
      return fallback;
    }
    return n.as<std::string>();
  }
  void fail(const YAML::Node& n, const std::string& key, const std::string& what) {
    if (error.empty()) error = where(n, key) + what;
  }
  void check_keys(const YAML::Node& map, const std::string& ctx, std::initializer_list<const char*> allowed) {
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; })) {
        fail(YAML::Node(kv.first), ctx + k, "unknown key");
      }
    }
  }
};

Result<Scenario> parse_scenario(const YAML::Node& root, const std::string& path) {
  Reader r{path, {}};
  if (!root.IsMap()) return make_error(Errc::kInvalidArgument, path + ": a scenario is a YAML mapping");
  r.check_keys(root, "",
               {"version", "name", "description", "duration_s", "target", "person", "people", "occlusions",
                "gone_at_s", "distractors", "lamps", "loop", "faults", "walls", "pillars", "bars", "robots"});
  const bool fleet = static_cast<bool>(root["robots"]);
  Scenario s;
  if (r.text(root, "version", "") != "1")
    r.fail(root["version"] ? root["version"] : root, "version", "must be 1");
  s.name = r.text(root, "name", std::filesystem::path(path).stem().string());
  s.description = r.text(root, "description", "");
  s.duration_s = r.number(root, "duration_s", 30, 1, 3600);
  s.target = r.text(root, "target", "both");
  if (s.target != "ir" && s.target != "aruco" && s.target != "both")
    r.fail(root["target"], "target", "expected ir, aruco or both");
  s.gone_at_s = r.number(root, "gone_at_s", -1, -1, 3600);
  // A path: where a person starts and the steps they walk (or stand).
  auto read_path = [&](const YAML::Node& node, const std::string& ctx, double& x, double& y,
                       std::vector<PathStep>& steps_out) {
    std::tie(x, y) = r.point(node, "start");
    const YAML::Node steps = node["path"];
    if (steps && !steps.IsSequence()) r.fail(steps, ctx + "path", "expected a list of steps");
    if (!steps || !steps.IsSequence()) return;
    for (const auto& step : steps) {
      PathStep p;
      if (step["pause_s"]) {
        r.check_keys(step, ctx + "path.", {"pause_s"});
        p.pause_s = r.number(step, "pause_s", 0, 0, 3600);
      } else {
        r.check_keys(step, ctx + "path.", {"to", "speed_mps"});
        std::tie(p.x_m, p.y_m) = r.point(step, "to");
        p.speed_mps = r.number(step, "speed_mps", 0.5, 0.05, 5);
      }
      steps_out.push_back(p);
    }
  };
  auto read_loop = [&](const YAML::Node& node, const std::string& ctx) {
    if (!node["loop"]) return false;
    try {
      return node["loop"].as<bool>();
    } catch (const YAML::Exception&) {
      r.fail(node["loop"], ctx + "loop", "expected true or false");
      return false;
    }
  };
  auto check_loop = [&](bool loop, const YAML::Node& at, const std::string& key, double x, double y,
                        const std::vector<PathStep>& steps) {
    if (!loop) return;
    const PathStep* last = nullptr;
    for (const PathStep& p : steps) {
      if (p.speed_mps > 0) last = &p;
    }
    if (last == nullptr || std::hypot(last->x_m - x, last->y_m - y) > 1e-6)
      r.fail(at, key, "a looping path must end at its start");
  };
  const YAML::Node person = root["person"];
  bool have_target = false;
  if (person) {
    if (!person.IsMap()) {
      r.fail(person, "person", "expected start and path");
    } else {
      r.check_keys(person, "person.", {"start", "path"});
      read_path(person, "person.", s.start_x_m, s.start_y_m, s.path);
      have_target = true;
    }
  }
  if (const YAML::Node people = root["people"]; people && !people.IsSequence()) {
    r.fail(people, "people", "expected a list of people");
  } else if (people) {
    for (const auto& n : people) {
      if (!n.IsMap()) {
        r.fail(n, "people", "expected a person: {name, wears, start, path}");
        continue;
      }
      r.check_keys(n, "people.",
                   {"name", "target", "wears", "start", "path", "loop", "blink_period_s", "marker_id"});
      bool is_target = false;
      if (n["target"]) {
        try {
          is_target = n["target"].as<bool>();
        } catch (const YAML::Exception&) {
          r.fail(n["target"], "people.target", "expected true or false");
        }
      }
      Person p;
      p.name = r.text(n, "name", "person " + std::to_string(s.people.size() + 2));
      p.wears = r.text(n, "wears", is_target ? "both" : "none");
      if (p.wears != "ir" && p.wears != "aruco" && p.wears != "both" && p.wears != "none")
        r.fail(n["wears"], "people.wears", "expected ir, aruco, both or none");
      if (is_target && fleet) {
        r.fail(n["target"], "people.target", "a fleet's robots name whom they follow (robots: follows:)");
        continue;
      }
      if (is_target) {
        if (n["marker_id"])
          r.fail(n["marker_id"], "people.marker_id",
                 "the target's marker is the robot's config (aruco.marker_id)");
        if (have_target) {
          r.fail(n["target"], "people.target",
                 "the scenario has its target already (one person: or target: true)");
          continue;
        }
        if (p.wears == "none") r.fail(n["wears"], "people.wears", "the target wears ir, aruco or both");
        if (n["loop"]) r.fail(n["loop"], "people.loop", "the target's loop is the scenario's loop: key");
        if (n["blink_period_s"])
          r.fail(n["blink_period_s"], "people.blink_period_s",
                 "the target's beacon code is the robot's config (beacon.blink_period_s)");
        if (root["target"] && p.wears != s.target)
          r.fail(n["wears"] ? n["wears"] : n, "people.wears",
                 "differs from the scenario's target: " + s.target);
        read_path(n, "people.", s.start_x_m, s.start_y_m, s.path);
        s.target = p.wears;
        s.target_name = p.name;
        have_target = true;
        continue;
      }
      read_path(n, "people.", p.start_x_m, p.start_y_m, p.path);
      p.loop = read_loop(n, "people.");
      p.blink_period_s = r.number(n, "blink_period_s", 0, 0, 10);
      p.marker_id = static_cast<std::int64_t>(r.integer(n, "marker_id", -1, 0, 1023));
      check_loop(p.loop, n["loop"], "people.loop", p.start_x_m, p.start_y_m, p.path);
      s.people.push_back(std::move(p));
    }
  }
  if (fleet) {
    if (person)
      r.fail(person, "person", "a fleet's people are all under people:, each followed by its robot");
    for (const char* key : {"target", "occlusions", "gone_at_s", "faults", "loop"}) {
      if (root[key]) r.fail(root[key], key, "not with robots: (each robot's person is one of people:)");
    }
    const YAML::Node robots = root["robots"];
    if (!robots.IsSequence() || robots.size() == 0) {
      r.fail(robots, "robots", "expected a list of robots: {name, start: [x, y, yaw], follows, set}");
    } else {
      for (const auto& n : robots) {
        if (!n.IsMap()) {
          r.fail(n, "robots", "expected a robot: {name, start: [x, y, yaw], follows, set}");
          continue;
        }
        r.check_keys(n, "robots.", {"name", "start", "follows", "set"});
        RobotSpec spec;
        spec.name = r.text(n, "name", "");
        const bool safe = !spec.name.empty() && std::all_of(spec.name.begin(), spec.name.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
        });
        if (!safe)
          r.fail(n["name"] ? n["name"] : n, "robots.name", "expected a name of letters, digits, - and _");
        for (const RobotSpec& o : s.robots) {
          if (o.name == spec.name) r.fail(n["name"], "robots.name", "two robots named '" + spec.name + "'");
        }
        const YAML::Node start = n["start"];
        if (!start || !start.IsSequence() || start.size() != 3) {
          r.fail(start ? start : n, "robots.start", "expected [x, y, yaw] (metres, metres, radians)");
        } else {
          YAML::Node holder;
          holder["p"] = YAML::Node(YAML::NodeType::Sequence);
          holder["p"].push_back(start[0]);
          holder["p"].push_back(start[1]);
          std::tie(spec.x_m, spec.y_m) = r.point(holder, "p");
          YAML::Node yaw;
          yaw["yaw"] = start[2];
          spec.yaw_rad = r.number(yaw, "yaw", 0, -10, 10);
        }
        spec.follows = r.text(n, "follows", "");
        const bool known = std::any_of(s.people.begin(), s.people.end(),
                                       [&](const Person& p) { return p.name == spec.follows; });
        if (!known) {
          r.fail(n["follows"] ? n["follows"] : n, "robots.follows",
                 "expected the name of one of people: ('" + spec.follows + "' is none)");
        } else {
          const Person& p = *std::find_if(s.people.begin(), s.people.end(),
                                          [&](const Person& q) { return q.name == spec.follows; });
          if (p.wears == "none")
            r.fail(n["follows"], "robots.follows", p.name + " wears neither beacon nor marker");
        }
        if (const YAML::Node set = n["set"]) {
          if (!set.IsMap()) {
            r.fail(set, "robots.set", "expected KEY: VALUE pairs of the config");
          } else {
            for (const auto& kv : set) {
              if (!kv.second.IsScalar()) {
                r.fail(kv.second, "robots.set." + kv.first.as<std::string>(), "expected a value");
                continue;
              }
              spec.set.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
            }
          }
        }
        s.robots.push_back(std::move(spec));
      }
    }
  } else if (!have_target) {
    r.fail(root, "person", "missing: expected person: {start, path}, or a people: entry with target: true");
  }
  // Geometry: lists of [x, y] points.
  auto read_points = [&](const YAML::Node& n, const std::string& key, std::size_t min_points) {
    std::vector<std::pair<double, double>> points;
    const YAML::Node list = n["points"];
    if (!list || !list.IsSequence() || list.size() < min_points) {
      r.fail(list ? list : n, key + ".points",
             "expected a list of at least " + std::to_string(min_points) + " [x, y] points");
      return points;
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      YAML::Node holder;
      holder["p"] = list[i];
      if (!list[i].IsSequence()) {
        r.fail(list[i], key + ".points", "expected [x, y] in metres");
        continue;
      }
      points.push_back(r.point(holder, "p"));
    }
    for (std::size_t i = 1; i < points.size(); ++i) {
      if (std::hypot(points[i].first - points[i - 1].first, points[i].second - points[i - 1].second) < 1e-3)
        r.fail(list[i], key + ".points", "two consecutive points are the same");
    }
    return points;
  };
  for (const auto& w : root["walls"]) {
    r.check_keys(w, "walls.", {"points"});
    s.walls.push_back({read_points(w, "walls", 2)});
  }
  for (const auto& n : root["pillars"]) {
    if (n["radius_m"]) {
      r.check_keys(n, "pillars.", {"at", "radius_m"});
      Pillar p;
      p.points.push_back(r.point(n, "at"));
      p.radius_m = r.number(n, "radius_m", 0.2, 0.01, 10);
      s.pillars.push_back(p);
    } else {
      r.check_keys(n, "pillars.", {"points"});
      s.pillars.push_back({read_points(n, "pillars", 3), 0});
    }
  }
  if (const YAML::Node bars = root["bars"]) {
    if (!bars.IsMap()) {
      r.fail(bars, "bars", "expected {rms_m, reacquire_s, walking_margin_m, standing_driven_m}");
    } else {
      r.check_keys(bars, "bars.", {"rms_m", "reacquire_s", "walking_margin_m", "standing_driven_m"});
      s.bars.rms_m = r.number(bars, "rms_m", 0, 0.01, 5);
      s.bars.reacquire_s = r.number(bars, "reacquire_s", 0, 0.1, 60);
      s.bars.walking_margin_m = r.number(bars, "walking_margin_m", 0, 0.01, 5);
      s.bars.standing_driven_m = r.number(bars, "standing_driven_m", 0, 0.01, 5);
    }
  }
  for (const auto& o : root["occlusions"]) {
    r.check_keys(o, "occlusions.", {"from_s", "to_s"});
    const sim::Interval occ{r.number(o, "from_s", 0, 0, 3600), r.number(o, "to_s", 0, 0, 3600)};
    if (occ.to_s < occ.from_s) r.fail(o["to_s"] ? o["to_s"] : o, "occlusions.to_s", "ends before from_s");
    s.occlusions.push_back(occ);
  }
  for (const auto& d : root["distractors"]) {
    r.check_keys(d, "distractors.", {"at"});
    s.distractors.push_back(r.point(d, "at"));
  }
  for (const auto& l : root["lamps"]) {
    r.check_keys(l, "lamps.", {"at", "height_m"});
    Lamp lamp;
    std::tie(lamp.x_m, lamp.y_m) = r.point(l, "at");
    lamp.height_m = r.number(l, "height_m", 2.0, 0, 20);
    s.lamps.push_back(lamp);
  }
  if (const YAML::Node faults = root["faults"]; faults && r.error.empty()) {
    // A plan's mapping (faults, cycle), or just its list of faults.
    auto events = parse_fault_plan(faults, path, s.duration_s, true);
    if (!events) {
      r.error = events.error().message;
    } else {
      s.faults = *events;
      for (const FaultEvent& e : s.faults) {
        if (e.kind == FaultKind::kOcclusion) s.occlusions.push_back({e.start_s, e.end_s()});
      }
    }
  }
  s.loop = read_loop(root, "");
  check_loop(s.loop, root["loop"], "loop", s.start_x_m, s.start_y_m, s.path);
  if (!r.error.empty()) return make_error(Errc::kInvalidArgument, r.error);
  return s;
}
}  // namespace

Result<Scenario> load_scenario(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return make_error(Errc::kInvalidArgument, path + ": cannot read the scenario file");
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kInvalidArgument, path + ":" + std::to_string(e.mark.line + 1) + ":" +
                                                  std::to_string(e.mark.column + 1) +
                                                  ": YAML syntax error: " + e.msg);
  }
  try {
    return parse_scenario(root, path);
  } catch (const YAML::Exception& e) {
    // A node of the wrong shape where the reader did not expect one (a map for a number, a list of maps).
    return make_error(Errc::kInvalidArgument, path + ":" + std::to_string(e.mark.line + 1) + ":" +
                                                  std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

Result<Scenario> find_scenario(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".yaml")) {
    return load_scenario(name_or_path);
  }
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("FOLLOWD_SCENARIOS")) dirs.emplace_back(env);
  char exe[4096] = {};
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    // build/<preset>/src/followd → <source>/config/scenarios; installed: <prefix>/bin →
    // <prefix>/share/followd
    const std::filesystem::path bin =
        std::filesystem::path(std::string(exe, static_cast<std::size_t>(n))).parent_path();
    dirs.push_back(bin / "../../../config/scenarios");
    dirs.push_back(bin / "../share/followd/scenarios");
  }
  dirs.emplace_back("config/scenarios");
  dirs.emplace_back("/usr/share/followd/scenarios");
  for (const auto& d : dirs) {
    const auto f = d / (name_or_path + ".yaml");
    std::error_code ec;
    if (std::filesystem::is_regular_file(f, ec)) return load_scenario(f.string());
  }
  return make_error(Errc::kInvalidArgument,
                    "no scenario named '" + name_or_path +
                        "' (looked in config/scenarios and /usr/share/followd/scenarios)");
}

Status check_detector(const Scenario& s, Detector detector) {
  if (s.wears(detector)) return {};
  return make_error(Errc::kInvalidArgument, "scenario '" + s.name + "': the person wears " +
                                                (s.target == "ir" ? "an IR beacon" : "an ArUco marker") +
                                                " only (target: " + s.target + ") and the detector is " +
                                                detector_name(detector) +
                                                ": nothing to follow (set detector: " + s.target +
                                                ", or the scenario's target: both)");
}

Scenario fleet_view(const Scenario& fleet, std::size_t k) {
  const RobotSpec& robot = fleet.robots.at(k);
  // The fleet's frame into the robot's: where it starts is its base frame.
  auto to_view = [start = kobuki::Pose2d{robot.x_m, robot.y_m, robot.yaw_rad}](double& x, double& y) {
    const Eigen::Vector2d p = to_base({x, y}, start);
    x = p.x(), y = p.y();
  };
  auto place = [&](Person& p) {
    to_view(p.start_x_m, p.start_y_m);
    for (PathStep& step : p.path) {
      if (step.speed_mps > 0) to_view(step.x_m, step.y_m);
    }
  };
  Scenario v = fleet;
  v.robots.clear();
  v.people.clear();
  v.frame_x_m = robot.x_m;
  v.frame_y_m = robot.y_m;
  v.frame_yaw_rad = robot.yaw_rad;
  for (std::size_t i = 0; i < fleet.people.size(); ++i) {
    Person p = fleet.people[i];
    p.phase_index = static_cast<int>(i);
    place(p);
    if (p.name != robot.follows) {
      v.people.push_back(std::move(p));
      continue;
    }
    v.target = p.wears;
    v.target_name = p.name;
    v.start_x_m = p.start_x_m;
    v.start_y_m = p.start_y_m;
    v.path = p.path;
    v.loop = p.loop;
    v.target_blink_period_s = p.blink_period_s;
    v.target_marker_id = p.marker_id;
    v.target_phase_index = p.phase_index;
  }
  for (Wall& w : v.walls) {
    for (auto& [x, y] : w.points) to_view(x, y);
  }
  for (Pillar& p : v.pillars) {
    for (auto& [x, y] : p.points) to_view(x, y);
  }
  for (auto& [x, y] : v.distractors) to_view(x, y);
  for (Lamp& l : v.lamps) to_view(l.x_m, l.y_m);
  return v;
}

std::vector<std::string> fleet_overrides(const Scenario& fleet, std::size_t k) {
  const RobotSpec& robot = fleet.robots.at(k);
  std::vector<std::string> out;
  for (const Person& p : fleet.people) {
    if (p.name != robot.follows) continue;
    char v[32];
    const auto [end, ec] =
        std::to_chars(v, v + sizeof v, p.blink_period_s);  // shortest, and reads back exactly
    out.push_back("beacon.blink_period_s=" + std::string(v, ec == std::errc() ? end : v));
    if (p.marker_id >= 0) out.push_back("aruco.marker_id=" + std::to_string(p.marker_id));
  }
  out.insert(out.end(), robot.set.begin(), robot.set.end());
  return out;
}

Trajectory::Trajectory(const Scenario& s) : occlusions_(s.occlusions), gone_at_s_(s.gone_at_s) {
  sample(s.start_x_m, s.start_y_m, s.path, s.loop, s.duration_s);
}

Trajectory::Trajectory(const Person& p, double duration_s) {
  sample(p.start_x_m, p.start_y_m, p.path, p.loop, duration_s);
}

void Trajectory::sample(double start_x, double start_y, const std::vector<PathStep>& path, bool loop,
                        double duration_s) {
  double x = start_x, y = start_y, speed = 0, paused = 0;
  std::size_t next = 0;
  const auto n = static_cast<std::size_t>(duration_s / kStepS) + 2;
  samples_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (loop && next >= path.size()) {
      cycle_ = i;  // one lap sampled: at() wraps around it
      break;
    }
    bool walking = false;
    if (next < path.size()) {
      const PathStep& w = path[next];
      if (w.speed_mps <= 0) {
        speed = 0;
        paused += kStepS;
        if (paused >= w.pause_s) ++next, paused = 0;
      } else {
        const double dx = w.x_m - x, dy = w.y_m - y, d = std::hypot(dx, dy);
        const bool stop_next = next + 1 >= path.size() || path[next + 1].speed_mps <= 0;
        const double brake = stop_next ? std::sqrt(2.0 * kPersonAccelMps2 * d) : w.speed_mps;
        speed = std::min({w.speed_mps, speed + kPersonAccelMps2 * kStepS, std::max(brake, 0.05)});
        walking = true;
        if (d <= speed * kStepS) {
          x = w.x_m, y = w.y_m;
          ++next;
        } else {
          x += dx / d * speed * kStepS, y += dy / d * speed * kStepS;
        }
      }
    }
    samples_.push_back({x, y, walking});
  }
}

Trajectory::Sample Trajectory::at(double t_s) const {
  if (cycle_ > 0) t_s = std::fmod(std::max(0.0, t_s), static_cast<double>(cycle_) * kStepS);
  const double f = std::clamp(t_s / kStepS, 0.0, static_cast<double>(samples_.size() - 1));
  const auto i = static_cast<std::size_t>(f);
  const std::size_t j = std::min(i + 1, samples_.size() - 1);
  const double a = f - static_cast<double>(i);
  return {samples_[i].x_m + a * (samples_[j].x_m - samples_[i].x_m),
          samples_[i].y_m + a * (samples_[j].y_m - samples_[i].y_m), samples_[i].walking};
}

double Trajectory::speed_at(double t_s) const {
  const Sample a = at(t_s - kStepS), b = at(t_s + kStepS);
  return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / (2 * kStepS);
}

bool Trajectory::visible(double t_s) const {
  if (gone(t_s)) return false;
  return std::none_of(occlusions_.begin(), occlusions_.end(),
                      [&](const Interval& o) { return t_s >= o.from_s && t_s < o.to_s; });
}

}  // namespace followd::sim
