// SPDX-License-Identifier: Apache-2.0
// The person's trail.
#include "control/trail.hpp"

#include <algorithm>
#include <cmath>

namespace followd::control {
namespace {
constexpr std::size_t kLookAhead = 10;  // the nearest point is looked for among this many (1.5 m of trail)
double distance(const TrailPoint& a, double x, double y) {
  return std::hypot(a.x_m - x, a.y_m - y);
}
}  // namespace

void Trail::add(double x_m, double y_m) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return;
  if (count_ > 0 && distance(newest(), x_m, y_m) < kSpacingM) return;
  if (count_ == kCapacity) pop();
  points_[(head_ + count_) % kCapacity] = {x_m, y_m};
  ++count_;
}

void Trail::pop() {
  head_ = (head_ + 1) % kCapacity;
  --count_;
}

std::size_t Trail::advance(double x_m, double y_m) {
  if (count_ == 0) return 0;
  std::size_t nearest = 0;
  double best = distance(at(0), x_m, y_m);
  for (std::size_t i = 1; i < count_ && i < kLookAhead; ++i) {
    const double d = distance(at(i), x_m, y_m);
    if (d < best) best = d, nearest = i;
  }
  for (std::size_t i = 0; i < nearest; ++i) pop();
  std::size_t reached = 0;
  while (count_ > 0 && distance(next(), x_m, y_m) < kReachedM) pop(), ++reached;
  return reached;
}

TrailPoint Trail::ahead(double x_m, double y_m, double ahead_m) const {
  double along = distance(at(0), x_m, y_m);
  for (std::size_t i = 1; i < count_ && along < ahead_m; ++i) {
    const TrailPoint a = at(i - 1);
    along += distance(at(i), a.x_m, a.y_m);
    if (along >= ahead_m) return at(i);
  }
  return along >= ahead_m ? at(0) : newest();
}

double Trail::length_from(double x_m, double y_m) const {
  if (count_ == 0) return 0;
  double length = distance(at(0), x_m, y_m);
  for (std::size_t i = 1; i < count_; ++i) {
    const TrailPoint a = at(i - 1);
    length += distance(at(i), a.x_m, a.y_m);
  }
  return length;
}

double Trail::bend_to(double x_m, double y_m) const {
  if (count_ == 0) return 0;
  const TrailPoint a = at(0);
  const double cx = x_m - a.x_m, cy = y_m - a.y_m, chord2 = cx * cx + cy * cy;
  double bend = 0;
  for (std::size_t i = 1; i < count_; ++i) {
    const TrailPoint p = at(i);
    const double px = p.x_m - a.x_m, py = p.y_m - a.y_m;
    const double s = chord2 > 0 ? std::clamp((px * cx + py * cy) / chord2, 0.0, 1.0) : 0.0;
    bend = std::max(bend, std::hypot(px - s * cx, py - s * cy));
  }
  return bend;
}

void ObstacleMemory::add(double x_m, double y_m, double now_s) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return;
  const Seen& last = seen_[(next_ + kCapacity - 1) % kCapacity];
  if (count_ > 0 && std::hypot(last.x_m - x_m, last.y_m - y_m) < kSpacingM) {
    seen_[(next_ + kCapacity - 1) % kCapacity].t_s = now_s;  // the same spot, seen again
    return;
  }
  seen_[next_] = {x_m, y_m, now_s};
  next_ = (next_ + 1) % kCapacity;
  if (count_ < kCapacity) ++count_;
}

bool ObstacleMemory::any_within(double x_m, double y_m, double radius_m, double now_s,
                                double max_age_s) const {
  for (std::size_t i = 0; i < count_; ++i) {
    const Seen& s = seen_[i];
    if (now_s - s.t_s <= max_age_s && std::hypot(s.x_m - x_m, s.y_m - y_m) <= radius_m) return true;
  }
  return false;
}

}  // namespace followd::control
