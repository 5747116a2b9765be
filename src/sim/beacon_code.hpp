// SPDX-License-Identifier: Apache-2.0
// A coded beacon's apex LED as the simulated cameras see it: dark for `dark_s` once every `period_s` from
// `phase_s` on, lit otherwise; a camera's exposure that straddles an edge sees it partly lit.
#pragma once

#include <algorithm>
#include <cmath>

namespace followd::sim {

struct BlinkCode {
  double period_s = 0;  // 0: a steady beacon
  double dark_s = 0.1;
  double phase_s = 0;

  /// The fraction of the exposure [t_s - exposure_s, t_s] during which the apex LED is lit.
  double lit_fraction(double t_s, double exposure_s) const {
    if (period_s <= 0 || dark_s <= 0) return 1.0;
    const double e = std::max(exposure_s, 1e-6);
    const double from = t_s - e;
    // The dark intervals [phase + k period, phase + k period + dark) that may overlap the exposure.
    const double k0 = std::floor((from - phase_s - dark_s) / period_s);
    double dark = 0;
    for (double k = k0; k <= k0 + 2 + e / period_s; ++k) {
      const double a = phase_s + k * period_s, b = a + dark_s;
      dark += std::max(0.0, std::min(b, t_s) - std::max(a, from));
    }
    return std::clamp(1.0 - dark / e, 0.0, 1.0);
  }
};

/// What the simulated cameras' exposure is (the rendered frames' and the synthetic detector's).
constexpr double kExposureS = 0.01;
/// An apex lit for less than this part of the exposure is below the detector's threshold.
constexpr double kApexSeenFraction = 0.3;

}  // namespace followd::sim
