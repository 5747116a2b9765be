// SPDX-License-Identifier: Apache-2.0
// The Hungarian method on a padded square matrix.
#include "tracking/assignment.hpp"

#include <algorithm>

namespace followd::tracking {
namespace {

// The square problem: the real rows and columns, then one "left unassigned" column per row (every row may
// be left alone at kMiss) and one padding row per real column (cost 0). A forbidden pair costs kBig, more
// than leaving the row unassigned, so it is never chosen while a "left" column is free, and there is one
// for every row. kMiss above every gated cost makes the solution assign as many rows as the gates allow,
// then the cheapest way (the usual global nearest neighbour).
constexpr double kMiss = 1e9;
constexpr double kBig = 1e12;
constexpr std::size_t kSquare = 2 * AssignmentProblem::kCapacity;

}  // namespace

void AssignmentProblem::reset(std::size_t rows, std::size_t cols) {
  rows_ = std::min(rows, kCapacity);
  cols_ = std::min(cols, kCapacity);
  for (auto& row : cost_) row.fill(kForbidden);
  assigned_.fill(kUnassigned);
}

std::size_t AssignmentProblem::solve() {
  assigned_.fill(kUnassigned);
  if (rows_ == 0 || cols_ == 0) return 0;
  const std::size_t n = rows_ + cols_;
  auto a = [&](std::size_t i, std::size_t j) -> double {  // 1-based, as the method is written
    --i, --j;
    if (i < rows_) {
      if (j < cols_) return cost_[i][j] < kMiss ? cost_[i][j] : kBig;
      return kMiss;
    }
    return 0.0;
  };
  // Potentials u (rows), v (columns); p[j] = the row matched to column j; way[j] = the previous column on
  // the augmenting path.
  std::array<double, kSquare + 1> u{}, v{}, minv{};
  std::array<std::size_t, kSquare + 1> p{}, way{};
  std::array<bool, kSquare + 1> used{};
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::fill(minv.begin(), minv.begin() + static_cast<std::ptrdiff_t>(n + 1),
              std::numeric_limits<double>::infinity());
    std::fill(used.begin(), used.begin() + static_cast<std::ptrdiff_t>(n + 1), false);
    do {
      used[j0] = true;
      const std::size_t i0 = p[j0];
      double delta = std::numeric_limits<double>::infinity();
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a(i0, j) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::size_t assigned = 0;
  for (std::size_t j = 1; j <= cols_; ++j) {
    const std::size_t i = p[j];
    if (i >= 1 && i <= rows_ && cost_[i - 1][j - 1] < kMiss) {
      assigned_[i - 1] = static_cast<int>(j - 1);
      ++assigned;
    }
  }
  return assigned;
}

}  // namespace followd::tracking
