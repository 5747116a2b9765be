// SPDX-License-Identifier: Apache-2.0
// Camera model: projection, unprojection, camera_info files.
#include "perception/camera_model.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>

namespace followd::perception {

void intrinsics_to_entries(const Intrinsics& k, const std::string& prefix,
                           std::map<std::string, std::string>& out) {
  auto number = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  out[prefix + ".width"] = std::to_string(k.width);
  out[prefix + ".height"] = std::to_string(k.height);
  out[prefix + ".fx"] = number(k.fx);
  out[prefix + ".fy"] = number(k.fy);
  out[prefix + ".cx"] = number(k.cx);
  out[prefix + ".cy"] = number(k.cy);
  out[prefix + ".model"] = k.model == Distortion::kEquidistant ? "equidistant" : "plumb_bob";
  std::string d;
  for (const double v : k.d) d += (d.empty() ? "" : " ") + number(v);
  out[prefix + ".d"] = d;
}

Result<Intrinsics> intrinsics_from_entries(const std::map<std::string, std::string>& in,
                                           const std::string& prefix) {
  Intrinsics k;
  auto text = [&](const char* name) -> const std::string* {
    const auto it = in.find(prefix + "." + name);
    return it == in.end() ? nullptr : &it->second;
  };
  auto number = [&](const char* name, double& v) -> Status {
    const std::string* t = text(name);
    char* end = nullptr;
    if (t == nullptr) return make_error(Errc::kInvalidArgument, prefix + "." + name + ": missing");
    v = std::strtod(t->c_str(), &end);
    if (t->empty() || *end != '\0' || !std::isfinite(v))
      return make_error(Errc::kInvalidArgument, prefix + "." + name + ": '" + *t + "' is not a number");
    return {};
  };
  double w = 0, h = 0;
  for (auto [name, v] : {std::pair<const char*, double*>{"width", &w},
                         {"height", &h},
                         {"fx", &k.fx},
                         {"fy", &k.fy},
                         {"cx", &k.cx},
                         {"cy", &k.cy}}) {
    if (auto st = number(name, *v); !st) return st.error();
  }
  if (!(w >= 1 && w <= 1e5 && h >= 1 && h <= 1e5 && k.fx > 0 && k.fy > 0))
    return make_error(Errc::kInvalidArgument, prefix + ": the size or focal length is out of range");
  k.width = static_cast<int>(w), k.height = static_cast<int>(h);
  const std::string* model = text("model");
  if (model == nullptr || (*model != "equidistant" && *model != "plumb_bob"))
    return make_error(Errc::kInvalidArgument, prefix + ".model: expected equidistant or plumb_bob");
  k.model = *model == "equidistant" ? Distortion::kEquidistant : Distortion::kPlumbBob;
  const std::string* d = text("d");
  if (d == nullptr) return make_error(Errc::kInvalidArgument, prefix + ".d: missing");
  const char* p = d->c_str();
  for (double& v : k.d) {
    char* end = nullptr;
    v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v))
      return make_error(Errc::kInvalidArgument, prefix + ".d: '" + *d + "' is not five numbers");
    p = end;
  }
  return k;
}

Intrinsics simulated_fisheye() {
  Intrinsics k;
  k.fx = k.fy = 320.0 / (100.0 * std::numbers::pi / 180.0);  // 100° from the centre at the image's edge
  return k;
}

Eigen::Matrix3d body_from_optical() {
  Eigen::Matrix3d m;
  // optical z (forward) → body x; optical x (right) → body −y; optical y (down) → body −z
  m << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return m;
}

CameraModel::CameraModel(const Intrinsics& k, const CameraConfig& mount) : k_(k) {
  const Eigen::Matrix3d r_base_body = (Eigen::AngleAxisd(mount.yaw_rad, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(mount.pitch_rad, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(mount.roll_rad, Eigen::Vector3d::UnitX()))
                                          .toRotationMatrix();
  base_from_cam_.linear() = r_base_body * body_from_optical();
  base_from_cam_.translation() = Eigen::Vector3d(mount.x_m, mount.y_m, mount.z_m);
  // The widest angle the lens is used for: where the projection leaves the image's circumscribed circle,
  // where a distortion polynomial would fold back, or 110° (a 220° lens), whichever comes first.
  const double r_max =
      std::hypot(std::max(k_.cx, k_.width - k_.cx), std::max(k_.cy, k_.height - k_.cy)) / focal_px();
  constexpr double kLimitRad = 110.0 * std::numbers::pi / 180.0;
  if (k_.model == Distortion::kEquidistant) {
    double last = 0, th = 0;
    for (; th < kLimitRad; th += 0.005) {
      const double d = distort_theta(th);
      if (d >= r_max || d < last) break;
      last = d;
    }
    max_theta_ = th;
  } else {
    max_theta_ = std::min(std::atan(r_max), 80.0 * std::numbers::pi / 180.0);
  }
}

double CameraModel::distort_theta(double th) const {
  const double t2 = th * th;
  return th * (1 + t2 * (k_.d[0] + t2 * (k_.d[1] + t2 * (k_.d[2] + t2 * k_.d[3]))));
}

bool CameraModel::project(const Eigen::Vector3d& p, Eigen::Vector2d& px) const {
  const double r = std::hypot(p.x(), p.y());
  if (k_.model == Distortion::kEquidistant) {
    const double theta = std::atan2(r, p.z());
    if (theta > max_theta_) return false;
    const double td = distort_theta(theta);
    const double s = r > 1e-12 ? td / r : 0.0;
    px = {k_.fx * p.x() * s + k_.cx, k_.fy * p.y() * s + k_.cy};
  } else {
    if (p.z() <= 1e-9) return false;
    const double x = p.x() / p.z(), y = p.y() / p.z(), r2 = x * x + y * y;
    if (std::atan(std::sqrt(r2)) > max_theta_) return false;
    const double radial = 1 + r2 * (k_.d[0] + r2 * (k_.d[1] + r2 * k_.d[4]));
    const double xd = x * radial + 2 * k_.d[2] * x * y + k_.d[3] * (r2 + 2 * x * x);
    const double yd = y * radial + k_.d[2] * (r2 + 2 * y * y) + 2 * k_.d[3] * x * y;
    px = {k_.fx * xd + k_.cx, k_.fy * yd + k_.cy};
  }
  return px.x() >= 0 && px.y() >= 0 && px.x() < k_.width && px.y() < k_.height;
}

Eigen::Vector3d CameraModel::unproject(const Eigen::Vector2d& px) const {
  const double xd = (px.x() - k_.cx) / k_.fx, yd = (px.y() - k_.cy) / k_.fy;
  if (k_.model == Distortion::kEquidistant) {
    const double td = std::hypot(xd, yd);
    if (td < 1e-12) return Eigen::Vector3d::UnitZ();
    double th = td;  // Newton on θ_d(θ) = td
    for (int i = 0; i < 10; ++i) {
      const double t2 = th * th;
      const double f = distort_theta(th) - td;
      const double df = 1 + t2 * (3 * k_.d[0] + t2 * (5 * k_.d[1] + t2 * (7 * k_.d[2] + t2 * 9 * k_.d[3])));
      const double step = f / df;
      th -= step;
      if (std::abs(step) < 1e-12) break;
    }
    const double s = std::sin(th) / td;
    return Eigen::Vector3d(xd * s, yd * s, std::cos(th)).normalized();
  }
  double x = xd, y = yd;  // fixed-point iteration for the plumb-bob model
  for (int i = 0; i < 20; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k_.d[0] + r2 * (k_.d[1] + r2 * k_.d[4]));
    const double dx = 2 * k_.d[2] * x * y + k_.d[3] * (r2 + 2 * x * x);
    const double dy = k_.d[2] * (r2 + 2 * y * y) + 2 * k_.d[3] * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return Eigen::Vector3d(x, y, 1).normalized();
}

Result<Intrinsics> load_camera_info(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return make_error(Errc::kConfig, path + ": cannot read the camera_info file");
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kConfig, path + ":" + std::to_string(e.mark.line + 1) + ":" +
                                         std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  auto where = [&](const YAML::Node& n, const std::string& key) {
    return path + ":" + std::to_string(n.Mark().line + 1) + ":" + std::to_string(n.Mark().column + 1) + ": " +
           key + ": ";
  };
  Intrinsics k;
  try {
    if (!root.IsMap()) return make_error(Errc::kConfig, path + ": expected a camera_info mapping");
    for (const char* key :
         {"image_width", "image_height", "camera_matrix", "distortion_model", "distortion_coefficients"}) {
      if (!root[key]) return make_error(Errc::kConfig, path + ": " + key + ": missing");
    }
    k.width = root["image_width"].as<int>();
    k.height = root["image_height"].as<int>();
    if (k.width < 16 || k.height < 16 || k.width > 8192 || k.height > 8192) {
      return make_error(Errc::kConfig, where(root["image_width"], "image_width") + "implausible image size");
    }
    const YAML::Node m = root["camera_matrix"]["data"];
    if (!m || !m.IsSequence() || m.size() != 9) {
      return make_error(Errc::kConfig,
                        where(root["camera_matrix"], "camera_matrix.data") + "expected 9 numbers");
    }
    k.fx = m[0].as<double>(), k.cx = m[2].as<double>(), k.fy = m[4].as<double>(), k.cy = m[5].as<double>();
    if (!(k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) && std::isfinite(k.cy))) {
      return make_error(Errc::kConfig, where(m, "camera_matrix.data") + "focal lengths must be positive");
    }
    const std::string model = root["distortion_model"].as<std::string>();
    const YAML::Node d = root["distortion_coefficients"]["data"];
    if (model == "equidistant") {
      k.model = Distortion::kEquidistant;
      if (!d || !d.IsSequence() || d.size() != 4) {
        return make_error(Errc::kConfig,
                          where(root["distortion_coefficients"], "distortion_coefficients.data") +
                              "equidistant needs 4 coefficients (k1..k4)");
      }
    } else if (model == "plumb_bob") {
      k.model = Distortion::kPlumbBob;
      if (!d || !d.IsSequence() || d.size() != 5) {
        return make_error(Errc::kConfig,
                          where(root["distortion_coefficients"], "distortion_coefficients.data") +
                              "plumb_bob needs 5 coefficients (k1, k2, p1, p2, k3)");
      }
    } else {
      return make_error(Errc::kConfig, where(root["distortion_model"], "distortion_model") + "'" + model +
                                           "' is not supported (equidistant or plumb_bob)");
    }
    for (std::size_t i = 0; i < d.size(); ++i) k.d[i] = d[i].as<double>();
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kConfig, path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return k;
}

std::string camera_info_yaml(const Intrinsics& k, const std::string& name, double rms_px) {
  std::ostringstream o;
  o.precision(10);
  o << "# reprojection RMS " << rms_px << " px\nimage_width: " << k.width << "\nimage_height: " << k.height
    << "\ncamera_name: " << name << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << k.fx << ", 0, "
    << k.cx << ", 0, " << k.fy << ", " << k.cy << ", 0, 0, 1]\n";
  const bool eq = k.model == Distortion::kEquidistant;
  o << "distortion_model: " << (eq ? "equidistant" : "plumb_bob")
    << "\ndistortion_coefficients:\n  rows: 1\n  cols: " << (eq ? 4 : 5) << "\n  data: [";
  for (int i = 0; i < (eq ? 4 : 5); ++i) o << (i ? ", " : "") << k.d[static_cast<std::size_t>(i)];
  o << "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << k.fx << ", 0, " << k.cx << ", 0, 0, " << k.fy
    << ", " << k.cy << ", 0, 0, 0, 1, 0]\n";
  return o.str();
}

cv::Rect CameraModel::rows_between(double low_m, double high_m, double nearest_m, int margin_px) const {
  // The image row is monotonic in the height and in the range along each bearing (for a camera that is
  // nearly level): the extremes lie at the nearest and the farthest range. The heights and ranges between
  // cover a pitched or rolled camera.
  const std::array<double, 9> ranges_m = {nearest_m,      1.5 * nearest_m, 2.5 * nearest_m,
                                          5 * nearest_m,  10 * nearest_m,  20 * nearest_m,
                                          40 * nearest_m, 160 * nearest_m, 1e4};
  const std::array<double, 3> heights_m = {low_m, 0.5 * (low_m + high_m), high_m};
  const Eigen::Isometry3d cam_from_base = base_from_cam_.inverse();
  const Eigen::Vector3d at = base_from_cam_.translation();
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  for (int deg = -180; deg < 180; ++deg) {
    const double a = deg * (std::numbers::pi / 180.0);
    for (const double r : ranges_m) {
      for (const double h : heights_m) {
        const Eigen::Vector3d p(at.x() + r * std::cos(a), at.y() + r * std::sin(a), h);
        Eigen::Vector2d px;
        if (!project(cam_from_base * p, px) || px.x() < 0 || px.x() >= k_.width) continue;
        y0 = std::min(y0, px.y()), y1 = std::max(y1, px.y());
      }
    }
  }
  if (!(y0 <= y1)) return {};
  const int top = std::max(0, static_cast<int>(std::floor(y0)) - margin_px);
  const int bottom = std::min(k_.height, static_cast<int>(std::ceil(y1)) + 1 + margin_px);
  if (bottom <= top) return {};
  return cv::Rect(0, top, k_.width, bottom - top);
}

}  // namespace followd::perception
