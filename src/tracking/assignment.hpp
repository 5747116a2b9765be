// SPDX-License-Identifier: Apache-2.0
// The global nearest-neighbour assignment of one frame's observations to the tracks: the Hungarian method
// (Kuhn-Munkres with potentials, O(rows²·cols)) on a small cost matrix of fixed capacity, so that the control
// tick never allocates. Pairs outside the gate carry kForbidden and are never assigned.
// Reentrant.
#pragma once

#include <array>
#include <cstddef>
#include <limits>

namespace followd::tracking {

/// A rectangular cost matrix of at most kCapacity rows (observations) and columns (tracks).
class AssignmentProblem {
 public:
  static constexpr std::size_t kCapacity = 16;
  /// A pair that may not be assigned (outside the gate, or another identity).
  static constexpr double kForbidden = std::numeric_limits<double>::infinity();
  static constexpr int kUnassigned = -1;

  /// Starts a problem of `rows` x `cols` (each clamped to kCapacity), every pair forbidden.
  void reset(std::size_t rows, std::size_t cols);
  void set(std::size_t row, std::size_t col, double cost) { cost_[row][col] = cost; }
  double cost(std::size_t row, std::size_t col) const { return cost_[row][col]; }
  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return cols_; }

  /// Solves for the assignment of least total cost among the allowed pairs: each row gets at most one
  /// column and each column at most one row; a row is left unassigned when every allowed pair would cost
  /// more than leaving it (its forbidden pairs, or a column another row needs more). Returns how many rows
  /// were assigned; `column_of(row)` is the column or kUnassigned.
  std::size_t solve();
  int column_of(std::size_t row) const { return assigned_[row]; }

 private:
  std::size_t rows_ = 0, cols_ = 0;
  std::array<std::array<double, kCapacity>, kCapacity> cost_{};
  std::array<int, kCapacity> assigned_{};
};

}  // namespace followd::tracking
