// SPDX-License-Identifier: Apache-2.0
// Small worlds for the simulation's tests: the target standing, and a stranger.
#pragma once

#include <string>

#include "sim/scenario.hpp"

namespace followd::sim::test {

/// A 10 s scenario whose target stands at (x, y).
inline Scenario standing(double x, double y) {
  Scenario s;
  s.duration_s = 10;
  s.start_x_m = x, s.start_y_m = y;
  return s;
}

/// Someone else standing at (x, y), wearing `wears`.
inline Person stranger(double x, double y, const std::string& wears = "none") {
  Person p;
  p.name = "stranger";
  p.wears = wears;
  p.start_x_m = x, p.start_y_m = y;
  return p;
}

}  // namespace followd::sim::test
