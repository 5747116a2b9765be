// SPDX-License-Identifier: Apache-2.0
// The paper's empirical correction for fisheye cameras: a quadratic map from the bearing and range a detector
// measures to the true (Euclidean) ones, fitted per camera from recorded pairs. Reentrant.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace followd::perception {

struct QuadraticMap {
  std::array<double, 3> bearing{0, 1, 0};  // true = c0 + c1 b + c2 b²
  std::array<double, 3> range{0, 1, 0};    // true = c0 + c1 r + c2 r²
  double map_bearing(double b) const { return bearing[0] + b * (bearing[1] + b * bearing[2]); }
  double map_range(double r) const { return range[0] + r * (range[1] + r * range[2]); }
};

struct MappingSample {
  double measured_bearing_rad, measured_range_m, true_bearing_rad, true_range_m;
};

struct MappingFit {
  QuadraticMap map;
  double bearing_rms_rad = 0, bearing_max_rad = 0;
  double range_rms_m = 0, range_max_m = 0;
  std::size_t samples = 0;
};

/// Reads "measured_bearing_rad,measured_range_m,true_bearing_rad,true_range_m" rows (a header line is
/// allowed); errors name the file and line.
[[nodiscard]] Result<std::vector<MappingSample>> read_mapping_samples(const std::string& path);
/// Least squares; needs at least 3 samples spread over their range.
[[nodiscard]] Result<MappingFit> fit_mapping(const std::vector<MappingSample>& samples);

}  // namespace followd::perception
