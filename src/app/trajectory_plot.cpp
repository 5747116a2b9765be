// SPDX-License-Identifier: Apache-2.0
// The top-view picture of a run.
#include "app/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.hpp"
#include "sim/world.hpp"

namespace followd::app {
namespace {

// A tick step of 1, 2 or 5 times a power of ten giving about `ticks` ticks over `span`.
double nice_step(double span, int ticks) {
  const double raw = std::max(span, 1e-9) / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

std::string label(double v, double step) {
  char b[32];
  std::snprintf(b, sizeof b, step < 1 ? "%.1f" : "%.0f", std::abs(v) < 1e-9 ? 0.0 : v);
  return b;
}

const cv::Scalar kInk(40, 40, 40), kGrid(232, 232, 232), kPerson(200, 120, 30), kPersonPale(220, 200, 170),
    kRobot(30, 140, 255), kLost(0, 0, 230), kHoldBand(238, 238, 238), kLostBand(225, 225, 255),
    kFaultBand(120, 200, 255), kWall(110, 110, 110), kOther(190, 140, 190), kOtherRobot(40, 100, 160),
    kTrack(130, 60, 130), kTrackFollowed(140, 80, 20);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, const cv::Scalar& colour,
          bool right = false, bool centre = false) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, size, 1, &base);
  if (right) at.x -= sz.width;
  if (centre) at.x -= sz.width / 2;
  cv::putText(img, s, at, kFont, size, colour, 1, cv::LINE_AA);
}

}  // namespace

PlotWorld plot_world(const sim::World& world, double t0_s, double t1_s) {
  PlotWorld w;
  for (const sim::World::Segment& g : world.segments())
    w.walls.push_back({g.a.x(), g.a.y(), g.b.x(), g.b.y()});
  for (const sim::World::Circle& c : world.round_pillars()) w.pillars.push_back({c.c.x(), c.c.y(), c.r});
  // Every 0.1 s, or coarser over a long run: at most 20 000 points a person.
  const double step_s = std::max(0.1, (t1_s - t0_s) / 20000);
  for (std::size_t i = 1; i < world.people(); ++i) {
    PlotWorld::Walker p{world.name(i), {}};
    for (double t = t0_s; t <= t1_s + 1e-9; t += step_s) {
      const Eigen::Vector2d c = world.chest(i, t);
      p.points.emplace_back(c.x(), c.y());
    }
    w.others.push_back(std::move(p));
  }
  return w;
}

void PlotTracks::add(std::uint32_t id, bool followed, double bx, double by, double rx, double ry,
                     double ryaw) {
  if (id == 0 || !std::isfinite(bx) || !std::isfinite(by)) return;
  const double x = rx + std::cos(ryaw) * bx - std::sin(ryaw) * by;
  const double y = ry + std::sin(ryaw) * bx + std::cos(ryaw) * by;
  // The newest tracks are at the end, and a tick's are among the last few.
  Track* t = nullptr;
  for (std::size_t i = tracks.size(); i-- > 0 && t == nullptr;) {
    if (tracks[i].id == id) t = &tracks[i];
  }
  if (t == nullptr) {
    if (tracks.size() >= kMaxTracks) return;
    tracks.push_back({id, false, {}});
    t = &tracks.back();
  }
  t->followed = t->followed || followed;
  if (!t->points.empty() && std::hypot(t->points.back().first - x, t->points.back().second - y) < min_step_m_)
    return;
  if (points_ >= kMaxPoints) {
    points_ = 0;
    for (Track& k : tracks) {
      std::size_t w = 0;
      for (std::size_t i = 0; i < k.points.size(); i += 2) k.points[w++] = k.points[i];
      if (!k.points.empty() && (k.points.size() - 1) % 2 != 0) k.points[w++] = k.points.back();  // its end
      k.points.resize(w);
      k.points.shrink_to_fit();
      points_ += w;
    }
    min_step_m_ *= 2;
  }
  t->points.emplace_back(x, y);
  most_ = std::max(most_, ++points_);
}

Status draw_trajectory(const std::vector<TrajectorySample>& samples, double standoff_m,
                       const std::string& title, const std::string& person_label, const std::string& path,
                       const PlotWorld& world, const PlotTracks& tracks) {
  constexpr int kW = 900, kHeader = 60, kStrip = 220;
  // The top view, fitted to the data with equal aspect: the box [minx, maxx] x [miny, maxy] plus half a
  // metre.
  double minx = 1e9, maxx = -1e9, miny = 1e9, maxy = -1e9;
  auto take = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    minx = std::min(minx, x), maxx = std::max(maxx, x), miny = std::min(miny, y), maxy = std::max(maxy, y);
  };
  for (const TrajectorySample& s : samples) {
    take(s.robot_x, s.robot_y);
    if (s.person_known) take(s.person_x, s.person_y);
  }
  // The walls may run on out of the picture; a pillar and the people who walked are in it.
  for (const PlotWorld::Disc& d : world.pillars) take(d.x - d.r, d.y - d.r), take(d.x + d.r, d.y + d.r);
  for (const auto* walkers : {&world.others, &world.robots}) {
    for (const PlotWorld::Walker& p : *walkers) {
      for (const auto& [x, y] : p.points) take(x, y);
    }
  }
  if (minx > maxx) minx = -1, maxx = 1, miny = -1, maxy = 1;
  const double pad = 0.5 + standoff_m;
  minx -= pad, maxx += pad, miny -= pad, maxy += pad;
  // The map is as tall as the data's aspect needs (a straight walk gets a flat map, not an empty band).
  const int kMap = std::clamp(static_cast<int>((maxy - miny) / (maxx - minx) * (kW - 80)) + 50, 260, 640);
  cv::Mat img(kHeader + kMap + kStrip, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  // The plot area inside the axes' labels.
  const int left = 60, right = kW - 20, top = kHeader + 18, bottom = kHeader + kMap - 40;
  const double scale = std::min((right - left) / (maxx - minx), (bottom - top) / (maxy - miny));
  const double cx = 0.5 * (minx + maxx), cy = 0.5 * (miny + maxy);
  // Centre the data; the visible world extends to the plot area's edges.
  const double vx0 = cx - 0.5 * (right - left) / scale, vx1 = cx + 0.5 * (right - left) / scale;
  const double vy0 = cy - 0.5 * (bottom - top) / scale, vy1 = cy + 0.5 * (bottom - top) / scale;
  auto px = [&](double x, double y) {  // world x right, y up on the picture
    return cv::Point(static_cast<int>(std::lround(left + (x - vx0) * scale)),
                     static_cast<int>(std::lround(bottom - (y - vy0) * scale)));
  };
  const double step = nice_step(std::max(vx1 - vx0, vy1 - vy0), 10);
  for (double g = std::ceil(vx0 / step) * step; g <= vx1; g += step) {
    cv::line(img, px(g, vy0), px(g, vy1), kGrid);
    text(img, label(g, step), {px(g, vy0).x, bottom + 18}, 0.4, kInk, false, true);
  }
  for (double g = std::ceil(vy0 / step) * step; g <= vy1; g += step) {
    cv::line(img, px(vx0, g), px(vx1, g), kGrid);
    text(img, label(g, step), {left - 6, px(vx0, g).y + 4}, 0.4, kInk, true);
  }
  cv::rectangle(img, {left, top}, {right, bottom}, {190, 190, 190});
  text(img, "x [m] (" + world.frame + ")", {left + (right - left) / 2, bottom + 36}, 0.42, kInk, false, true);
  cv::putText(img, "y [m]", {8, top - 2}, kFont, 0.42, kInk, 1, cv::LINE_AA);
  // The world beneath the run: walls and pillars filled dark, other people's paths pale with their names
  // where they ended. Lines leaving the plot area are clipped to it.
  cv::Mat map = img(cv::Rect(left, top, right - left + 1, bottom - top + 1));
  auto mp = [&](double x, double y) { return px(x, y) - cv::Point(left, top); };
  for (const PlotWorld::Segment& g : world.walls) {
    cv::line(map, mp(g.ax, g.ay), mp(g.bx, g.by), kWall, 4, cv::LINE_AA);
  }
  for (const PlotWorld::Disc& d : world.pillars) {
    cv::circle(map, mp(d.x, d.y), std::max(2, static_cast<int>(std::lround(d.r * scale))), kWall, cv::FILLED,
               cv::LINE_AA);
  }
  // A fleet's other robots the same way, in a colour of their own.
  for (const auto& [walkers, colour] :
       {std::pair{&world.others, kOther}, std::pair{&world.robots, kOtherRobot}}) {
    for (const PlotWorld::Walker& p : *walkers) {
      for (std::size_t i = 1; i < p.points.size(); ++i) {
        cv::line(map, mp(p.points[i - 1].first, p.points[i - 1].second),
                 mp(p.points[i].first, p.points[i].second), colour, 2, cv::LINE_AA);
      }
      if (!p.points.empty()) {
        const cv::Point at = mp(p.points.back().first, p.points.back().second);
        cv::circle(map, at, 4, colour, cv::FILLED);
        text(map, p.name, at + cv::Point(7, -5), 0.4, colour);
      }
    }
  }
  // The tracker's tracks over the world, thin, each with its id where it ended: the followed person's in the
  // person's colour, everyone else's in the others'.
  for (const PlotTracks::Track& t : tracks.tracks) {
    const cv::Scalar colour = t.followed ? kTrackFollowed : kTrack;
    for (std::size_t i = 1; i < t.points.size(); ++i) {
      cv::line(map, mp(t.points[i - 1].first, t.points[i - 1].second),
               mp(t.points[i].first, t.points[i].second), colour, 1, cv::LINE_AA);
    }
    if (!t.points.empty()) {
      const cv::Point at = mp(t.points.back().first, t.points.back().second);
      cv::circle(map, at, 2, colour, cv::FILLED);
      char id[16];
      std::snprintf(id, sizeof id, "#%u", static_cast<unsigned>(t.id));
      text(map, id, at + cv::Point(4, 12), 0.35, colour);
    }
  }
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const TrajectorySample& a = samples[i - 1];
    const TrajectorySample& b = samples[i];
    if (a.person_known && b.person_known) {
      cv::line(img, px(a.person_x, a.person_y), px(b.person_x, b.person_y), b.visible ? kPerson : kPersonPale,
               2, cv::LINE_AA);
    }
    const bool lost = b.state == control::FollowerState::kSearch || b.state == control::FollowerState::kLost;
    cv::line(img, px(a.robot_x, a.robot_y), px(b.robot_x, b.robot_y), lost ? kLost : kRobot, 2, cv::LINE_AA);
  }
  const TrajectorySample* last_person = nullptr;
  for (const TrajectorySample& s : samples) {
    if (s.person_known) last_person = &s;
  }
  if (last_person != nullptr) {
    const cv::Point at = px(last_person->person_x, last_person->person_y);
    cv::circle(img, at, static_cast<int>(standoff_m * scale), {180, 180, 180}, 1, cv::LINE_AA);
    cv::circle(img, at, 5, kPerson, cv::FILLED);
    char d[48];
    std::snprintf(d, sizeof d, "standoff %.2f m", standoff_m);
    text(img, d,
         {at.x + static_cast<int>(0.71 * standoff_m * scale) + 4,
          at.y - static_cast<int>(0.71 * standoff_m * scale)},
         0.4, {150, 150, 150});
  }
  if (!samples.empty()) {
    const TrajectorySample& last = samples.back();
    const cv::Point r = px(last.robot_x, last.robot_y);
    cv::circle(img, r, 6, kRobot, cv::FILLED);
    cv::line(img, r,
             px(last.robot_x + 0.4 * std::cos(last.robot_yaw), last.robot_y + 0.4 * std::sin(last.robot_yaw)),
             kRobot, 2, cv::LINE_AA);
  }
  // The header: title and legend.
  cv::putText(img, title, {20, 24}, kFont, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  int x = 20;
  auto legend = [&](const std::string& name, const cv::Scalar& colour, bool band) {
    if (band) {
      cv::rectangle(img, {x, 38}, {x + 18, 50}, colour, cv::FILLED);
      cv::rectangle(img, {x, 38}, {x + 18, 50}, {200, 200, 200});
    } else {
      cv::line(img, {x, 44}, {x + 18, 44}, colour, 2, cv::LINE_AA);
    }
    cv::putText(img, name, {x + 24, 49}, kFont, 0.42, kInk, 1, cv::LINE_AA);
    int base = 0;
    x += 24 + cv::getTextSize(name, kFont, 0.42, 1, &base).width + 22;
  };
  legend(person_label, kPerson, false);
  legend("robot", kRobot, false);
  legend("robot searching or lost", kLost, false);
  legend("hold", kHoldBand, true);
  legend("search / lost", kLostBand, true);
  if (!world.walls.empty() || !world.pillars.empty()) legend("obstacles", kWall, false);
  if (!world.others.empty()) legend("others", kOther, false);
  if (!world.robots.empty()) legend("other robots", kOtherRobot, false);
  if (!tracks.tracks.empty()) legend("tracks #id", kTrack, false);
  const bool any_fault =
      std::any_of(samples.begin(), samples.end(), [](const TrajectorySample& s) { return s.faulted; });
  if (any_fault) legend("fault", kFaultBand, true);

  // Distance over time, with the follower's states as bands behind it.
  const int sl = 60, sr = kW - 20, st = kHeader + kMap + 10, sb = kHeader + kMap + kStrip - 45;
  const double t0 = samples.empty() ? 0 : samples.front().t_s;
  const double t1 = samples.empty() ? 1 : std::max(samples.back().t_s, t0 + 1e-3);
  double dmax = standoff_m * 1.5;
  for (const TrajectorySample& s : samples) {
    if (std::isfinite(s.distance_m)) dmax = std::max(dmax, s.distance_m);
  }
  const double dstep = nice_step(dmax, 4);
  dmax = std::ceil(dmax / dstep) * dstep;
  auto pp = [&](double t, double d) {
    return cv::Point(static_cast<int>(std::lround(sl + (t - t0) / (t1 - t0) * (sr - sl))),
                     static_cast<int>(std::lround(sb - std::clamp(d, 0.0, dmax) / dmax * (sb - st))));
  };
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const control::FollowerState state = samples[i - 1].state;
    const bool lost = state == control::FollowerState::kSearch || state == control::FollowerState::kLost;
    if (!lost && state != control::FollowerState::kHold) continue;
    cv::rectangle(img, pp(samples[i - 1].t_s, dmax), pp(samples[i].t_s, 0), lost ? kLostBand : kHoldBand,
                  cv::FILLED);
  }
  // Faults: a stripe along the top of the strip, so that the state bands stay visible beneath.
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (!samples[i - 1].faulted) continue;
    const cv::Point a = pp(samples[i - 1].t_s, dmax), b = pp(samples[i].t_s, dmax);
    cv::rectangle(img, {a.x, a.y}, {std::max(b.x, a.x + 1), a.y + 8}, kFaultBand, cv::FILLED);
  }
  for (double d = 0; d <= dmax + 1e-9; d += dstep) {
    cv::line(img, pp(t0, d), pp(t1, d), kGrid);
    text(img, label(d, dstep), {sl - 6, pp(t0, d).y + 4}, 0.4, kInk, true);
  }
  const double tstep = nice_step(t1 - t0, 10);
  for (double t = std::ceil(t0 / tstep) * tstep; t <= t1 + 1e-9; t += tstep) {
    cv::line(img, pp(t, 0), {pp(t, 0).x, pp(t, 0).y + 4}, kInk);
    text(img, label(t, tstep), {pp(t, 0).x, sb + 18}, 0.4, kInk, false, true);
  }
  cv::rectangle(img, pp(t0, dmax), pp(t1, 0), {190, 190, 190});
  cv::line(img, pp(t0, standoff_m), pp(t1, standoff_m), {150, 150, 150}, 1);
  text(img, "standoff", {sr - 4, pp(t1, standoff_m).y - 4}, 0.38, {120, 120, 120}, true);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i - 1].distance_m) || !std::isfinite(samples[i].distance_m)) continue;
    cv::line(img, pp(samples[i - 1].t_s, samples[i - 1].distance_m),
             pp(samples[i].t_s, samples[i].distance_m), {60, 60, 60}, 1, cv::LINE_AA);
  }
  // The follower's state changes as ticks along the top of the strip: green into follow, grey into hold,
  // red into search or lost (a robot that fidgets shows a comb here).
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const control::FollowerState state = samples[i].state;
    if (state == samples[i - 1].state) continue;
    const cv::Scalar colour = state == control::FollowerState::kFollow ? cv::Scalar(60, 170, 60)
                              : state == control::FollowerState::kHold ? cv::Scalar(150, 150, 150)
                                                                       : cv::Scalar(0, 0, 230);
    const cv::Point at = pp(samples[i].t_s, dmax);
    cv::line(img, at, {at.x, at.y + 10}, colour, 1);
  }
  cv::putText(img, "distance to the person [m]", {8, st - 2}, kFont, 0.42, kInk, 1, cv::LINE_AA);
  text(img, "time [s]; ticks at the top: state changes (green follow, grey hold, red search/lost)",
       {sl + (sr - sl) / 2, sb + 36}, 0.42, kInk, false, true);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) return Error{Errc::kIo, path + ": PNG encoding failed"};
  return write_file_atomically(path, {reinterpret_cast<const char*>(png.data()), png.size()});
}

}  // namespace followd::app
