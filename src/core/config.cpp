// SPDX-License-Identifier: Apache-2.0
// Layered configuration loading with errors that name FILE:LINE:COLUMN and the key path, and YAML output.
#include "core/config.hpp"

#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace followd {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string suggestion(const std::string& path) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const KeySpec& k : config_schema()) {
    const std::size_t d = edit_distance(path, k.path);
    if (d < best_d) {
      best_d = d;
      best = k.path;
    }
  }
  if (best_d <= std::max<std::size_t>(2, path.size() / 4)) return " (did you mean '" + best + "'?)";
  return "";
}

bool is_section(const std::string& path) {
  const std::string prefix = path + ".";
  return std::any_of(config_schema().begin(), config_schema().end(),
                     [&](const KeySpec& k) { return k.path.starts_with(prefix); });
}

const char* node_kind(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "a scalar";
  }
}

std::string format_number(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  return ec == std::errc{} ? std::string(buf, end) : std::string("?");
}

bool is_non_finite_literal(const std::string& text) {
  const std::string s = lower(text);
  return s == ".nan" || s == "nan" || s == ".inf" || s == "+.inf" || s == "-.inf" || s == "inf" ||
         s == "-inf";
}

std::string got_text(const YAML::Node& value, bool quoted) {
  if (!value.IsScalar()) return node_kind(value);
  return std::string(quoted ? "a quoted string '" : "'") + value.Scalar() + "'";
}

std::string range_text(const KeySpec& k) {
  std::string unit = k.unit.empty() ? "" : " " + k.unit;
  return "[" + format_number(k.min) + ", " + format_number(k.max) + "]" + unit;
}

bool parse_int(const std::string& text, std::int64_t& out) {
  std::string_view s = text;
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    negative = s[0] == '-';
    s.remove_prefix(1);
  }
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s.remove_prefix(2);
  }
  if (s.empty()) return false;
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (ec != std::errc{} || ptr != s.data() + s.size()) return false;
  out = negative ? -v : v;
  return true;
}

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE) return false;
  out = v;
  return true;
}

}  // namespace

std::string ConfigError::to_string() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += ": ";
  if (!key.empty()) s += key + ": ";
  s += message;
  return s;
}

/// Walks one YAML document against the schema.
struct ConfigWalker {
  ConfigLoader& loader;
  std::string file;

  ConfigLoader::Origin origin(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    return {file, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
  }

  void walk_map(const YAML::Node& map, const std::string& prefix) {
    std::map<std::string, int> seen;
    for (const auto& entry : map) {
      // yaml-cpp's iterator hands out a temporary pair: copy the node handles out of it.
      const YAML::Node key_node = entry.first;
      const YAML::Node value = entry.second;
      if (!key_node.IsScalar()) {
        loader.error(origin(key_node), prefix, "keys must be plain names");
        continue;
      }
      const std::string name = key_node.Scalar();
      const std::string path = prefix.empty() ? name : prefix + "." + name;
      const auto at = origin(key_node);
      if (auto [pos, fresh] = seen.emplace(name, at.line); !fresh) {
        loader.error(at, path, "duplicate key (first set on line " + std::to_string(pos->second) + ")");
        continue;
      }
      if (const KeySpec* spec = find_key(path)) {
        assign(*spec, value, at);
      } else if (is_section(path)) {
        if (!value.IsMap()) {
          loader.error(origin(value), path,
                       std::string("expected a mapping of keys, got ") + node_kind(value));
          continue;
        }
        walk_map(value, path);
      } else {
        loader.error(at, path, "unknown key" + suggestion(path));
      }
    }
  }

  void assign(const KeySpec& spec, const YAML::Node& value, const ConfigLoader::Origin& key_at) {
    const auto at = value.Mark().line >= 0 ? origin(value) : key_at;
    std::string why;
    ConfigValue parsed;
    if (parse_value(spec, value, parsed, why)) {
      spec.set(loader.config_, parsed);
      loader.origins_[spec.path] = at;
    } else {
      loader.error(at, spec.path, why);
    }
  }

  static bool parse_value(const KeySpec& spec, const YAML::Node& value, ConfigValue& out, std::string& why) {
    const bool quoted = value.IsScalar() && value.Tag() == "!";
    switch (spec.kind) {
      case ValueKind::kBool: {
        if (!value.IsScalar() || quoted) {
          why = std::string("expected true or false, got ") + (quoted ? "a quoted string" : node_kind(value));
          return false;
        }
        const std::string s = lower(value.Scalar());
        if (s == "true" || s == "yes" || s == "on") {
          out = true;
        } else if (s == "false" || s == "no" || s == "off") {
          out = false;
        } else {
          why = "expected true or false, got '" + value.Scalar() + "'";
          return false;
        }
        return true;
      }
      case ValueKind::kInt: {
        std::int64_t v = 0;
        if (!value.IsScalar() || quoted || !parse_int(value.Scalar(), v)) {
          why = "expected an integer in " + range_text(spec) + ", got " + got_text(value, quoted);
          return false;
        }
        if (static_cast<double>(v) < spec.min || static_cast<double>(v) > spec.max) {
          why = "value " + value.Scalar() + " is out of range " + range_text(spec);
          return false;
        }
        out = v;
        return true;
      }
      case ValueKind::kDouble: {
        double v = 0;
        if (value.IsScalar() && !quoted && is_non_finite_literal(value.Scalar())) {
          why = "value must be finite, got '" + value.Scalar() + "'";
          return false;
        }
        if (!value.IsScalar() || quoted || !parse_double(value.Scalar(), v)) {
          why = "expected a number in " + range_text(spec) + ", got " + got_text(value, quoted);
          return false;
        }
        if (!std::isfinite(v)) {
          why = "value must be finite, got '" + value.Scalar() + "'";
          return false;
        }
        if (v < spec.min || v > spec.max) {
          why = "value " + value.Scalar() + " is out of range " + range_text(spec);
          return false;
        }
        out = v;
        return true;
      }
      case ValueKind::kString: {
        if (!value.IsScalar()) {
          why = std::string("expected a string, got ") + node_kind(value);
          return false;
        }
        const std::string s = value.Scalar();
        if (!spec.choices.empty() &&
            std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
          why = "'" + s + "' is not one of:";
          for (const auto& c : spec.choices) why += " " + c;
          return false;
        }
        if (spec.check) {
          why = spec.check(s);
          if (!why.empty()) return false;
        }
        out = s;
        return true;
      }
      case ValueKind::kDoubleList: {
        if (!value.IsSequence()) {
          why = std::string("expected a list of ") + format_number(spec.min) + " numbers, got " +
                node_kind(value);
          return false;
        }
        std::vector<double> list;
        for (const YAML::Node& item : value) {
          double v = 0;
          if (!item.IsScalar() || !parse_double(item.Scalar(), v) || !std::isfinite(v)) {
            why = "list element " + std::to_string(list.size()) + " is not a finite number";
            return false;
          }
          list.push_back(v);
        }
        if (!list.empty() && static_cast<double>(list.size()) != spec.min) {
          why = "expected " + format_number(spec.min) + " numbers (or an empty list), got " +
                std::to_string(list.size());
          return false;
        }
        out = std::move(list);
        return true;
      }
    }
    return false;
  }

  void walk_document(const YAML::Node& root) {
    if (root.IsNull()) {
      loader.error({file, 1, 1}, "", "the file is empty; expected a mapping that starts with 'version: 1'");
      return;
    }
    if (!root.IsMap()) {
      loader.error(origin(root), "",
                   std::string("expected a mapping at the top level, got ") + node_kind(root));
      return;
    }
    const YAML::Node version = root["version"];
    if (!version) {
      loader.error({file, 1, 1}, "version", "missing; every config file must say 'version: 1'");
      return;
    }
    std::int64_t v = 0;
    if (!version.IsScalar() || !parse_int(version.Scalar(), v) || v != 1) {
      loader.error(origin(version), "version",
                   "unsupported version '" + (version.IsScalar() ? version.Scalar() : std::string("?")) +
                       "' (this followd reads version 1)");
      return;
    }
    walk_map(root, "");
  }
};

ConfigLoader::ConfigLoader() = default;

void ConfigLoader::error(const Origin& at, const std::string& key, const std::string& message) {
  errors_.push_back({at.file, at.line, at.column, key, message});
}

void ConfigLoader::error_at_key(const std::string& key, const std::string& message) {
  const auto it = origins_.find(key);
  error(it != origins_.end() ? it->second : Origin{"<defaults>", 0, 0}, key, message);
}

void ConfigLoader::apply_yaml_text(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    error({name, e.mark.line + 1, e.mark.column + 1}, "", "YAML syntax error: " + e.msg);
    return;
  }
  ConfigWalker{*this, name}.walk_document(root);
}

void ConfigLoader::apply_file(const std::string& path, bool optional) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (optional && errno == ENOENT) return;
    error({path, 0, 0}, "", std::string("cannot read the config file: ") + std::strerror(errno));
    return;
  }
  if (S_ISDIR(st.st_mode)) {
    error({path, 0, 0}, "", "is a directory, expected a YAML file");
    return;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error({path, 0, 0}, "", std::string("cannot read the config file: ") + std::strerror(errno));
    return;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    error({path, 0, 0}, "", "cannot read the config file");
    return;
  }
  files_.push_back(path);
  apply_yaml_text(text.str(), path);
}

void ConfigLoader::apply_dropins(const std::string& path) {
  const std::filesystem::path dir = path + ".d";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  if (ec) {
    error({dir.string(), 0, 0}, "", "cannot list the drop-in directory: " + ec.message());
    return;
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) apply_file(f.string());
}

void ConfigLoader::apply_override(const std::string& assignment) {
  ++override_count_;
  const auto eq = assignment.find('=');
  const Origin at{"--set", override_count_, eq == std::string::npos ? 1 : static_cast<int>(eq) + 2};
  if (eq == std::string::npos || eq == 0) {
    error(at, "", "expected key.path=value");
    return;
  }
  const std::string key = assignment.substr(0, eq);
  const KeySpec* spec = find_key(key);
  if (spec == nullptr) {
    error(at, key,
          (is_section(key) ? std::string("is a section, not a key") : "unknown key" + suggestion(key)));
    return;
  }
  if (key == "version") {
    error(at, key, "cannot be overridden");
    return;
  }
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    error(at, key, "YAML syntax error in the value: " + e.msg);
    return;
  }
  if (value.IsNull() && spec->kind == ValueKind::kString) value = YAML::Node(std::string());
  ConfigValue parsed;
  std::string why;
  if (!ConfigWalker::parse_value(*spec, value, parsed, why)) {
    error(at, key, why);
    return;
  }
  spec->set(config_, parsed);
  origins_[key] = at;
}

void ConfigLoader::finish() {
  const FollowerConfig& f = config_.follower;
  if (f.deadband_m >= f.standoff_m) {
    error_at_key("follower.deadband_m",
                 "must be smaller than follower.standoff_m (" + format_number(f.standoff_m) + " m)");
  }
  if (config_.safety.min_clearance_m >= f.standoff_m) {
    error_at_key("safety.min_clearance_m", "must be smaller than follower.standoff_m (" +
                                               format_number(f.standoff_m) +
                                               " m), or the robot never follows");
  }
  const KobukiConfig& k = config_.kobuki;
  if (!(k.battery_dangerous_v < k.battery_low_v && k.battery_low_v < k.battery_capacity_v)) {
    error_at_key("kobuki.battery_low_v", "battery levels must satisfy dangerous < low < capacity");
  }
  for (const CameraId id : kCameraIds) {
    const CameraConfig* cam = &config_.camera(id);
    if (cam->mapping_enabled && (cam->mapping_bearing.size() != 3 || cam->mapping_range.size() != 3)) {
      error_at_key(
          std::string("cameras.") + camera_key_name(id) + ".mapping.enabled",
          "the mapping is enabled but mapping.bearing and mapping.range do not both have 3 coefficients");
    }
  }
  if (config_.camera(CameraId::kFront).device.is_disabled() &&
      config_.camera(CameraId::kRear).device.is_disabled()) {
    error_at_key("cameras.rear.device", "both cameras are disabled: the robot could never see the person");
  }
  if (f.coast_s < f.target_timeout_s) {
    error_at_key("follower.coast_s", "must not be shorter than follower.target_timeout_s");
  }
  if (config_.beacon.min_height_m >= config_.beacon.max_height_m) {
    error_at_key("beacon.min_height_m", "must be smaller than beacon.max_height_m");
  }
  if (config_.aruco.min_height_m >= config_.aruco.max_height_m) {
    error_at_key("aruco.min_height_m", "must be smaller than aruco.max_height_m");
  }
  if (config_.beacon.min_side_px >= config_.beacon.max_side_px) {
    error_at_key("beacon.min_side_px", "must be smaller than beacon.max_side_px");
  }
  if (config_.recorder.mode == RecorderMode::kContinuous &&
      config_.recorder.max_disk_mb < config_.recorder.max_file_mb) {
    error_at_key("recorder.max_disk_mb", "must be at least recorder.max_file_mb");
  }
  const BeaconConfig& bc = config_.beacon;
  if (bc.blink_period_s > 0 &&
      bc.blink_period_s < 2 * bc.blink_dark_s + 2 * config_.tracker.blink_tolerance_s) {
    error_at_key("beacon.blink_period_s",
                 "must be 0 (a steady beacon) or at least twice beacon.blink_dark_s and "
                 "tracker.blink_tolerance_s (" +
                     format_number(2 * bc.blink_dark_s + 2 * config_.tracker.blink_tolerance_s) + " s)");
  }
}

ConfigLoader load_config(const std::string& file, const std::vector<std::string>& overrides,
                         bool file_optional) {
  ConfigLoader loader;
  if (!file.empty()) {
    loader.apply_file(file, file_optional);
    loader.apply_dropins(file);
  }
  for (const auto& o : overrides) loader.apply_override(o);
  if (loader.ok()) loader.finish();
  return loader;
}

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string value_text(const ConfigValue& v, const KeySpec& spec) {
  return std::visit(
      [&](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) {
          return x ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          if (spec.path.ends_with("address")) {
            char buf[16];
            std::snprintf(buf, sizeof buf, "0x%02llx", static_cast<unsigned long long>(x));
            return buf;
          }
          return std::to_string(x);
        } else if constexpr (std::is_same_v<T, double>) {
          std::string s = format_number(x);
          if (s.find_first_of(".e") == std::string::npos) s += ".0";
          return s;
        } else if constexpr (std::is_same_v<T, std::string>) {
          return quote(x);
        } else {
          std::string s = "[";
          for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + format_number(x[i]);
          return s + "]";
        }
      },
      v);
}

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

std::string describe(const KeySpec& k) {
  std::string s = k.doc;
  switch (k.kind) {
    case ValueKind::kBool:
      s += " (true/false)";
      break;
    case ValueKind::kInt:
    case ValueKind::kDouble:
      s += " " + range_text(k);
      break;
    case ValueKind::kDoubleList:
      s += " (3 numbers" + (k.unit.empty() ? "" : ", " + k.unit) + ", or [])";
      break;
    case ValueKind::kString:
      if (!k.choices.empty()) {
        s += " (one of:";
        for (const auto& c : k.choices) s += " " + c;
        s += ")";
      }
      break;
  }
  if (k.tunable) s += "; reloaded by SIGHUP";
  return s;
}

}  // namespace

std::string key_value_text(const KeySpec& spec, const Config& config) {
  return value_text(spec.get(config), spec);
}

std::string config_to_yaml(const Config& config, bool annotated) {
  std::string out;
  std::vector<std::string> open;  // the sections currently open
  for (const KeySpec& k : config_schema()) {
    std::vector<std::string> parts = split(k.path);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      if (annotated && i == 0) out += "\n";
      out += std::string(2 * i, ' ') + parts[i] + ":\n";
      open.push_back(parts[i]);
    }
    const std::string indent(2 * (parts.size() - 1), ' ');
    if (annotated) out += indent + "# " + describe(k) + "\n";
    out += indent + parts.back() + ": " + value_text(k.get(config), k) + "\n";
  }
  return out;
}

}  // namespace followd
