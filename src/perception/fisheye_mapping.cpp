// SPDX-License-Identifier: Apache-2.0
// Fitting the quadratic fisheye-to-Euclidean map.
#include "perception/fisheye_mapping.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <sstream>

namespace followd::perception {
namespace {

/// Fits y = c0 + c1 x + c2 x²; the residuals' RMS and maximum.
bool fit(const std::vector<double>& x, const std::vector<double>& y, std::array<double, 3>& c, double& rms,
         double& max) {
  const auto n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = x[static_cast<std::size_t>(i)];
    a(i, 0) = 1, a(i, 1) = v, a(i, 2) = v * v;
    b(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 3) return false;  // all samples at one or two values: the quadratic is not determined
  const Eigen::Vector3d sol = qr.solve(b);
  const Eigen::VectorXd r = a * sol - b;
  rms = std::sqrt(r.squaredNorm() / static_cast<double>(n));
  max = r.cwiseAbs().maxCoeff();
  c = {sol(0), sol(1), sol(2)};
  return true;
}

}  // namespace

Result<std::vector<MappingSample>> read_mapping_samples(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(Errc::kInvalidArgument, path + ": cannot read the samples file");
  std::vector<MappingSample> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    if (number == 1 && line.find_first_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos)
      continue;  // header
    std::stringstream ss(line);
    std::string cell;
    std::array<double, 4> v{};
    int k = 0;
    while (std::getline(ss, cell, ',') && k < 5) {
      char* end = nullptr;
      const double d = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || !std::isfinite(d)) {
        return make_error(Errc::kInvalidArgument, path + ":" + std::to_string(number) + ": column " +
                                                      std::to_string(k + 1) + " is not a number: '" + cell +
                                                      "'");
      }
      if (k < 4) v[static_cast<std::size_t>(k)] = d;
      ++k;
    }
    if (k != 4) {
      return make_error(Errc::kInvalidArgument,
                        path + ":" + std::to_string(number) +
                            ": expected 4 columns "
                            "(measured_bearing_rad, measured_range_m, true_bearing_rad, true_range_m), got " +
                            std::to_string(k));
    }
    out.push_back({v[0], v[1], v[2], v[3]});
  }
  return out;
}

Result<MappingFit> fit_mapping(const std::vector<MappingSample>& samples) {
  if (samples.size() < 3)
    return make_error(Errc::kInvalidArgument,
                      "at least 3 samples are needed, got " + std::to_string(samples.size()));
  std::vector<double> mb, tb, mr, tr;
  for (const MappingSample& s : samples) {
    mb.push_back(s.measured_bearing_rad);
    tb.push_back(s.true_bearing_rad);
    mr.push_back(s.measured_range_m);
    tr.push_back(s.true_range_m);
  }
  MappingFit f;
  f.samples = samples.size();
  if (!fit(mb, tb, f.map.bearing, f.bearing_rms_rad, f.bearing_max_rad)) {
    return make_error(Errc::kInvalidArgument, "the measured bearings take fewer than 3 distinct values");
  }
  if (!fit(mr, tr, f.map.range, f.range_rms_m, f.range_max_m)) {
    return make_error(Errc::kInvalidArgument, "the measured ranges take fewer than 3 distinct values");
  }
  return f;
}

}  // namespace followd::perception
