// SPDX-License-Identifier: Apache-2.0
// `followd plot`: the picture of a run on the robot, from its telemetry log.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/trajectory_plot.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "record/mcap_reader.hpp"
#include "runtime/telemetry.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace followd::app {
namespace {

std::optional<control::FollowerState> state_from_name(const std::string& name) {
  for (const auto s : {control::FollowerState::kIdle, control::FollowerState::kFollow,
                       control::FollowerState::kHold, control::FollowerState::kSearch,
                       control::FollowerState::kLost, control::FollowerState::kSafetyStop}) {
    if (name == control::follower_state_name(s)) return s;
  }
  return std::nullopt;
}

double number(const YAML::Node& n) {
  return n && !n.IsNull() ? n.as<double>() : std::nan("");
}

struct Parsed {
  std::vector<TrajectorySample> samples;
  PlotTracks tracks;
  std::size_t bad_lines = 0, events = 0, runs = 0;
};

void parse_telemetry_line(const std::string& path, const std::string& line, std::size_t lineno, Parsed& out,
                          double& t_offset);

// Reads one telemetry file, or a flight recording's tick records; a line that is not a record (torn by a
// power cut, edited) is reported and skipped.
bool read_telemetry(const std::string& path, Parsed& out, double& t_offset) {
  // A flight recording: its /follow channel holds the telemetry's tick records.
  if (record::is_mcap_file(path)) {
    std::vector<std::string> lines;
    const Status st =
        record::read_topic(path, "/follow", [&](TimeNs, std::string_view data) { lines.emplace_back(data); });
    if (!st) {
      std::fprintf(stderr, "followd plot: %s\n", st.error().message.c_str());
      if (lines.empty()) return false;
    }
    std::size_t lineno = 0;
    for (const std::string& line : lines) parse_telemetry_line(path, line, ++lineno, out, t_offset);
    return true;
  }
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "followd plot: cannot read %s\n", path.c_str());
    return false;
  }
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    parse_telemetry_line(path, line, lineno, out, t_offset);
  }
  return true;
}

// One telemetry line into the picture's samples; one that is not a record is reported and skipped.
void parse_telemetry_line(const std::string& path, const std::string& line, std::size_t lineno, Parsed& out,
                          double& t_offset) {
  {
    try {
      const YAML::Node n = YAML::Load(line);
      if (!n.IsMap()) throw YAML::Exception(YAML::Mark::null_mark(), "not a telemetry record");
      // Format 2 names carry their units; format 1 (no "format" key) wrote t, x, y, yaw, range.
      const int format = n["format"] ? n["format"].as<int>() : 1;
      if (format < 1 || format > runtime::kTelemetryFormat) {
        throw YAML::Exception(YAML::Mark::null_mark(), "unknown telemetry format " + std::to_string(format));
      }
      const bool v1 = format == 1;
      const char* t_key = v1 ? "t" : "t_s";
      const char* x_key = v1 ? "x" : "x_m";
      const char* y_key = v1 ? "y" : "y_m";
      if (!n[t_key]) throw YAML::Exception(YAML::Mark::null_mark(), "not a telemetry record");
      const double t = n[t_key].as<double>();
      if (n["event"]) {
        ++out.events;
        // A daemon restart counts time from zero again: the picture continues after the previous run.
        if (n["event"].as<std::string>() == "start") {
          ++out.runs;
          if (!out.samples.empty()) t_offset = out.samples.back().t_s + 1.0;
        }
        return;
      }
      const auto state = state_from_name(n["state"].as<std::string>());
      if (!state) throw YAML::Exception(YAML::Mark::null_mark(), "unknown state");
      TrajectorySample s;
      s.t_s = t + t_offset;
      s.robot_x = n[x_key].as<double>();
      s.robot_y = n[y_key].as<double>();
      s.robot_yaw = n[v1 ? "yaw" : "yaw_rad"].as<double>();
      s.state = *state;
      // A device fault as the daemon saw it: a safety stop for a device (not for the person or an obstacle).
      if (const YAML::Node safety = n["safety"]; safety && safety.IsScalar()) {
        static const char* const kDeviceReasons[] = {"bumper",         "cliff",    "wheel drop",
                                                     "base link down", "IMU lost", "cameras lost",
                                                     "battery low",    "overrun"};
        const std::string text = safety.Scalar();
        for (const char* reason : kDeviceReasons) s.faulted |= text.find(reason) != std::string::npos;
      }
      const YAML::Node target = n["target"];
      s.tracked = target && target.IsMap();
      s.visible = s.tracked;
      s.person_known = s.tracked;
      s.distance_m = std::nan("");
      if (s.tracked) {
        const double x = number(target[x_key]), y = number(target[y_key]);
        const double c = std::cos(s.robot_yaw), sn = std::sin(s.robot_yaw);
        s.person_x = s.robot_x + c * x - sn * y;
        s.person_y = s.robot_y + sn * x + c * y;
        s.distance_m = number(target[v1 ? "range" : "range_m"]);
        s.person_known = std::isfinite(s.person_x) && std::isfinite(s.person_y);
      }
      if (!std::isfinite(s.robot_x) || !std::isfinite(s.robot_y) || !std::isfinite(s.robot_yaw)) {
        throw YAML::Exception(YAML::Mark::null_mark(), "non-finite robot pose");
      }
      // Everyone tracked at this tick (format 2), in the base frame.
      if (const YAML::Node tracks = n["tracks"]; tracks && tracks.IsSequence()) {
        for (const YAML::Node& k : tracks) {
          if (!k.IsMap() || !k["id"]) continue;
          out.tracks.add(k["id"].as<std::uint32_t>(), k["followed"] && k["followed"].as<bool>(),
                         number(k[x_key]), number(k[y_key]), s.robot_x, s.robot_y, s.robot_yaw);
        }
      }
      out.samples.push_back(s);
    } catch (const YAML::Exception& e) {
      if (++out.bad_lines <= 5) {
        std::fprintf(stderr, "followd plot: %s:%zu: skipped, not a telemetry record (%s)\n", path.c_str(),
                     lineno, e.msg.c_str());
      }
    }
  }
}

// A column's header from its flattened key: the unit suffix written out, e.g. target.vx_mps → "target.vx
// [m/s]".
std::string header_of(const std::string& key) {
  static const std::pair<const char*, const char*> kUnits[] = {
      {"_radps", "rad/s"}, {"_mps2", "m/s^2"}, {"_mps", "m/s"}, {"_rad", "rad"},
      {"_ms", "ms"},       {"_s", "s"},        {"_m", "m"}};
  for (const auto& [suffix, unit] : kUnits) {
    const std::string sfx = suffix;
    if (key.size() > sfx.size() && key.compare(key.size() - sfx.size(), sfx.size(), sfx) == 0) {
      return key.substr(0, key.size() - sfx.size()) + " [" + unit + "]";
    }
  }
  return key;
}

void flatten(const YAML::Node& n, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& kv : n) {
    const std::string key = prefix + kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (v.IsMap()) {
      flatten(v, key + ".", out);
    } else if (v.IsScalar()) {
      out.emplace_back(key, v.Scalar());
    } else {
      out.emplace_back(key, "");  // null: no value (no target this tick)
    }
  }
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The tick records as one flat table: a column per field (nested fields joined with '.'), in the order they
// first appear, units in the headers; a field a record lacks is empty. Events and foreign lines are left out.
int write_csv(const std::vector<std::string>& files, const std::string& output) {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<std::pair<std::string, std::string>>> rows;
  std::size_t skipped = 0;
  for (const std::string& path : files) {
    std::ifstream in(path);
    if (!in) {
      std::fprintf(stderr, "followd plot: cannot read %s\n", path.c_str());
      return kExitNoInput;
    }
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        const YAML::Node n = YAML::Load(line);
        const int format = n.IsMap() && n["format"] ? n["format"].as<int>() : 1;
        if (!n.IsMap() || n["event"] || !(n["t_s"] || n["t"]) || format < 1 ||
            format > runtime::kTelemetryFormat) {
          if (!(n.IsMap() && n["event"])) ++skipped;
          continue;
        }
        std::vector<std::pair<std::string, std::string>> row;
        flatten(n, "", row);
        for (const auto& [key, value] : row) {
          if (index.emplace(key, columns.size()).second) columns.push_back(key);
        }
        rows.push_back(std::move(row));
      } catch (const YAML::Exception&) {
        ++skipped;
      }
    }
  }
  if (rows.empty()) {
    std::fprintf(stderr, "followd plot: no tick records in %s\n", files.back().c_str());
    return kExitDataErr;
  }
  // A field that is null in some records and an object in others (target) is the object's columns only.
  std::vector<std::string> kept;
  for (const std::string& c : columns) {
    const bool parent = std::any_of(columns.begin(), columns.end(),
                                    [&](const std::string& o) { return o.rfind(c + ".", 0) == 0; });
    if (!parent) kept.push_back(c);
  }
  columns = kept;
  index.clear();
  for (std::size_t c = 0; c < columns.size(); ++c) index[columns[c]] = c;
  std::string text;
  auto append_row = [&text](const std::vector<std::string>& fields) {
    for (std::size_t c = 0; c < fields.size(); ++c) {
      if (c > 0) text += ',';
      text += csv_field(fields[c]);
    }
    text += '\n';
  };
  std::vector<std::string> headers;
  for (const std::string& c : columns) headers.push_back(header_of(c));
  append_row(headers);
  std::vector<std::string> cells(columns.size());
  for (const auto& row : rows) {
    std::fill(cells.begin(), cells.end(), std::string());
    for (const auto& [key, value] : row) {
      if (const auto it = index.find(key); it != index.end()) cells[it->second] = value;
    }
    append_row(cells);
  }
  if (auto st = write_file_atomically(output, text); !st) {
    std::fprintf(stderr, "followd plot: %s\n", st.error().message.c_str());
    return kExitIoErr;
  }
  std::printf("%zu ticks, %zu columns, %zu lines skipped\ncsv %s\n", rows.size(), columns.size(), skipped,
              output.c_str());
  return kExitOk;
}

}  // namespace

int cmd_plot(const Args& args) {
  std::vector<std::string> files;
  std::string output, csv, scenario_name;
  double standoff_m = Config{}.follower.standoff_m;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    const bool v = i + 1 < args.rest.size();
    if (w == "--output" && v) {
      output = args.rest[++i];
    } else if (w == "--csv" && v) {
      csv = args.rest[++i];
    } else if (w == "--scenario" && v) {
      scenario_name = args.rest[++i];
    } else if (w == "--standoff-m" && v) {
      char* end = nullptr;
      standoff_m = std::strtod(args.rest[++i].c_str(), &end);
      if (*end != '\0' || !(standoff_m > 0 && standoff_m < 10)) {
        std::fprintf(stderr, "followd plot: --standoff-m expects metres in (0, 10), got '%s'\n",
                     args.rest[i].c_str());
        return kExitUsage;
      }
    } else if (w.rfind("--", 0) == 0) {
      std::fprintf(stderr, "followd plot: unexpected option '%s'%s\n", w.c_str(), v ? "" : " (or its value)");
      return kExitUsage;
    } else {
      files.push_back(w);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr,
                 "followd plot: give the telemetry file(s), oldest first, e.g. "
                 "/var/lib/followd/telemetry.jsonl.1 /var/lib/followd/telemetry.jsonl\n");
    return kExitUsage;
  }
  // A simulated run's world (its odometry frame is the world's): walls, pillars and the other people.
  std::optional<sim::World> world;
  if (!scenario_name.empty()) {
    auto scenario = sim::find_scenario(scenario_name);
    if (!scenario) {
      std::fprintf(stderr, "followd plot: --scenario: %s\n", scenario.error().message.c_str());
      return kExitNoInput;
    }
    world.emplace(*scenario);
  }
  if (!csv.empty()) {
    const int rc = write_csv(files, csv);
    if (rc != kExitOk || output.empty()) return rc;  // the picture too only when --output asks for it
  }
  if (output.empty()) output = files.back() + ".png";
  Parsed parsed;
  double t_offset = 0;
  for (const std::string& f : files) {
    if (!read_telemetry(f, parsed, t_offset)) return kExitNoInput;
  }
  if (parsed.bad_lines > 5) {
    std::fprintf(stderr, "followd plot: %zu lines skipped in all\n", parsed.bad_lines);
  }
  if (parsed.samples.empty()) {
    std::fprintf(stderr, "followd plot: no tick records in %s\n", files.back().c_str());
    return kExitDataErr;
  }
  std::map<std::string, double> per_state;
  std::size_t tracked = 0;
  double min_range = 1e9;
  for (std::size_t i = 0; i < parsed.samples.size(); ++i) {
    const TrajectorySample& s = parsed.samples[i];
    if (i > 0) {
      const double dt = s.t_s - parsed.samples[i - 1].t_s;
      if (dt > 0 && dt < 1.0) per_state[control::follower_state_name(parsed.samples[i - 1].state)] += dt;
    }
    tracked += s.tracked ? 1 : 0;
    if (std::isfinite(s.distance_m)) min_range = std::min(min_range, s.distance_m);
  }
  const double span = parsed.samples.back().t_s - parsed.samples.front().t_s;
  const double tracked_fraction = static_cast<double>(tracked) / static_cast<double>(parsed.samples.size());
  char title[256];
  std::snprintf(title, sizeof title, "telemetry: %.1f s, person tracked %.1f %% of ticks, closest %.2f m",
                span, 100 * tracked_fraction, min_range < 1e9 ? min_range : std::nan(""));
  const PlotWorld drawn =
      world ? plot_world(*world, parsed.samples.front().t_s, parsed.samples.back().t_s) : PlotWorld{};
  if (auto st = draw_trajectory(parsed.samples, standoff_m, title, "person as tracked (odometry frame)",
                                output, drawn, parsed.tracks);
      !st) {
    std::fprintf(stderr, "followd plot: %s\n", st.error().message.c_str());
    return kExitIoErr;
  }
  std::printf("%zu ticks over %.1f s in %zu run(s), %zu events, %zu lines skipped\n", parsed.samples.size(),
              span, parsed.runs, parsed.events, parsed.bad_lines);
  std::printf("person tracked in %.1f %% of the ticks", 100 * tracked_fraction);
  if (min_range < 1e9) std::printf(", closest %.2f m", min_range);
  std::printf("\ntime per state:");
  for (const auto& [name, s] : per_state) std::printf(" %s %.1f s", name.c_str(), s);
  std::printf("\npicture %s\n", output.c_str());
  return kExitOk;
}

}  // namespace followd::app
