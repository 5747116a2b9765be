// SPDX-License-Identifier: Apache-2.0
// The top-view picture of a run.
#include "app/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.hpp"

namespace followd::app {

Status draw_trajectory(const std::vector<TrajectorySample>& samples, double standoff_m,
                       const std::string& title, const std::string& person_label, const std::string& path) {
  constexpr int kW = 900, kMap = 700, kPlot = 200;
  cv::Mat img(kMap + kPlot, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  double minx = 0, maxx = 1, miny = -1, maxy = 1;
  for (const TrajectorySample& s : samples) {
    minx = std::min(minx, s.robot_x);
    maxx = std::max(maxx, s.robot_x);
    miny = std::min(miny, s.robot_y);
    maxy = std::max(maxy, s.robot_y);
    if (!s.person_known) continue;
    minx = std::min(minx, s.person_x);
    maxx = std::max(maxx, s.person_x);
    miny = std::min(miny, s.person_y);
    maxy = std::max(maxy, s.person_y);
  }
  const double margin = 1.0;
  minx -= margin, maxx += margin, miny -= margin, maxy += margin;
  const double scale = std::min((kW - 40) / (maxx - minx), (kMap - 60) / (maxy - miny));
  auto px = [&](double x, double y) {  // world x right, y up on the picture
    return cv::Point(static_cast<int>(20 + (x - minx) * scale),
                     static_cast<int>(kMap - 20 - (y - miny) * scale));
  };
  for (double g = std::ceil(minx); g <= maxx; g += 1)
    cv::line(img, px(g, miny), px(g, maxy), {235, 235, 235});
  for (double g = std::ceil(miny); g <= maxy; g += 1)
    cv::line(img, px(minx, g), px(maxx, g), {235, 235, 235});
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const TrajectorySample& a = samples[i - 1];
    const TrajectorySample& b = samples[i];
    if (a.person_known && b.person_known) {
      cv::line(img, px(a.person_x, a.person_y), px(b.person_x, b.person_y),
               b.visible ? cv::Scalar(200, 120, 30) : cv::Scalar(220, 200, 170), 2, cv::LINE_AA);
    }
    const bool lost = b.state == control::FollowerState::kSearch || b.state == control::FollowerState::kLost;
    cv::line(img, px(a.robot_x, a.robot_y), px(b.robot_x, b.robot_y),
             lost ? cv::Scalar(0, 0, 230) : cv::Scalar(30, 140, 255), 2, cv::LINE_AA);
  }
  const TrajectorySample* last_person = nullptr;
  for (const TrajectorySample& s : samples) {
    if (s.person_known) last_person = &s;
  }
  if (last_person != nullptr) {
    cv::circle(img, px(last_person->person_x, last_person->person_y), static_cast<int>(standoff_m * scale),
               {180, 180, 180}, 1, cv::LINE_AA);
    cv::circle(img, px(last_person->person_x, last_person->person_y), 5, {200, 120, 30}, cv::FILLED);
  }
  if (!samples.empty()) {
    const TrajectorySample& last = samples.back();
    const cv::Point r = px(last.robot_x, last.robot_y);
    cv::circle(img, r, 6, {30, 140, 255}, cv::FILLED);
    cv::line(img, r,
             px(last.robot_x + 0.4 * std::cos(last.robot_yaw), last.robot_y + 0.4 * std::sin(last.robot_yaw)),
             {30, 140, 255}, 2, cv::LINE_AA);
  }
  cv::putText(img, title, {20, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, person_label, {20, 46}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {200, 120, 30}, 1, cv::LINE_AA);
  int baseline = 0;
  const int label_w = cv::getTextSize(person_label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width;
  cv::putText(img, "robot (red: searching or lost)", {20 + label_w + 30, 46}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              {30, 140, 255}, 1, cv::LINE_AA);
  // Distance over time.
  const int top = kMap + 10, h = kPlot - 40;
  const double tmax = samples.empty() ? 1 : samples.back().t_s;
  const double dmax = 3.0;
  auto pp = [&](double t, double d) {
    return cv::Point(static_cast<int>(50 + t / tmax * (kW - 70)),
                     static_cast<int>(top + h - std::min(d, dmax) / dmax * h));
  };
  cv::rectangle(img, pp(0, dmax), pp(tmax, 0), {200, 200, 200});
  cv::line(img, pp(0, standoff_m), pp(tmax, standoff_m), {180, 180, 180}, 1);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i - 1].distance_m) || !std::isfinite(samples[i].distance_m)) continue;
    cv::line(img, pp(samples[i - 1].t_s, samples[i - 1].distance_m),
             pp(samples[i].t_s, samples[i].distance_m), {60, 60, 60}, 1, cv::LINE_AA);
  }
  // The follower's state changes as ticks along the top of the strip: green into follow, grey into hold,
  // red into search or lost (a robot that fidgets shows a comb here).
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const control::FollowerState st = samples[i].state;
    if (st == samples[i - 1].state) continue;
    const cv::Scalar colour = st == control::FollowerState::kFollow ? cv::Scalar(60, 170, 60)
                              : st == control::FollowerState::kHold ? cv::Scalar(150, 150, 150)
                                                                    : cv::Scalar(0, 0, 230);
    const cv::Point at = pp(samples[i].t_s, dmax);
    cv::line(img, at, {at.x, at.y + 10}, colour, 1);
  }
  cv::putText(
      img,
      "distance [m] over time [s]; grey line: standoff; ticks: state changes (green follow, grey hold, "
      "red search/lost)",
      {50, kMap + kPlot - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) return Error{Errc::kIo, path + ": PNG encoding failed"};
  return write_file_atomically(path, {reinterpret_cast<const char*>(png.data()), png.size()});
}

}  // namespace followd::app
