// SPDX-License-Identifier: Apache-2.0
// followd view.
#include "app/view.hpp"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "core/json.hpp"
#include "core/log.hpp"
#include "drivers/v4l2/capture.hpp"
#include "perception/aruco_detector.hpp"
#include "perception/camera_model.hpp"
#include "perception/ir_detector.hpp"
#include "perception/observation_builder.hpp"
#include "tracking/people_tracker.hpp"

namespace followd::app {
namespace {

constexpr int kFrameTimeoutMs = 200;
constexpr TimeNs kReopenNs = kNsPerSecond;
constexpr std::size_t kMaxRequestBody = 4096;  // the page takes no input: any body is refused past this
constexpr std::size_t kMaxTrianglesDrawn = 80;
constexpr std::size_t kMaxTriangleLabels = 10;

// BGR colours of the annotation; the page's legend names the same.
const cv::Scalar kBeacon(0, 255, 0);            // a detected beacon or marker
const cv::Scalar kBlob(0, 255, 255);            // a blob that may be an LED
const cv::Scalar kRejectedBlob(160, 160, 160);  // too large for an LED
const cv::Scalar kRejected(0, 0, 255);          // a triangle or square a constraint rejected
const cv::Scalar kNoPose(0, 140, 255);          // passed the constraints, no pose fits
const cv::Scalar kText(255, 255, 255);

std::string fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

cv::Point to_px(cv::Point2f p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(img, text, at + cv::Point(1, 1), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 2,
              cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

/// One camera: its capture, its detector, the latest annotated frame as JPEG and its status as JSON.
class ViewCamera {
 public:
  ViewCamera(CameraId id, const Config& config, runtime::VideoPort port, const perception::Intrinsics& k,
             int jpeg_quality)
      : id_(id),
        config_(config),
        port_(std::move(port)),
        camera_(k, config.camera(id)),
        ir_(config.beacon, camera_),
        aruco_(config.aruco, camera_),
        builder_(camera_, config.camera(id), id),
        jpeg_quality_(jpeg_quality),
        tracker_(config.tracker, config.detector == Detector::kAruco
                                     ? static_cast<std::int32_t>(config.aruco.marker_id)
                                     : kNoIdentity) {
    ir_.set_debug(&debug_);
    if (config.detector == Detector::kIr) {
      tracker_.set_person_code(
          {config.beacon.blink_period_s, config.beacon.blink_dark_s, config.tracker.blink_tolerance_s});
    }
    publish_status("starting");
  }
  ~ViewCamera() { stop(); }
  ViewCamera(const ViewCamera&) = delete;
  ViewCamera& operator=(const ViewCamera&) = delete;

  void start() {
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  CameraId id() const { return id_; }
  std::shared_ptr<const std::vector<std::uint8_t>> jpeg() const {
    std::lock_guard lock(mutex_);
    return jpeg_;
  }
  std::string status() const {
    std::lock_guard lock(mutex_);
    return status_;
  }

 private:
  void run() {
    v4l2::V4l2Capture capture(*port_.video, port_.path, config_.camera(id_));
    TimeNs next_open = 0;
    while (running_) {
      if (!capture.is_open()) {
        if (monotonic_now_ns() < next_open) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          continue;
        }
        if (auto st = capture.open(); !st) {
          error_ = st.error().message;
          publish_status("closed");
          next_open = monotonic_now_ns() + kReopenNs;
          continue;
        }
        error_.clear();
      }
      auto frame = capture.next(kFrameTimeoutMs);
      if (!frame) {
        if (frame.error().code == Errc::kTimeout) continue;
        error_ = frame.error().message;
        capture.close();
        publish_status("closed");
        next_open = monotonic_now_ns() + kReopenNs;
        continue;
      }
      const cv::Mat* gray = (*frame)->gray();
      if (!gray) {
        ++corrupt_;
        continue;
      }
      process(*gray, (*frame)->stamp_ns);
    }
  }

  void process(const cv::Mat& gray, TimeNs stamp_ns) {
    const TimeNs t0 = monotonic_now_ns();
    cv::Mat img;
    cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
    JsonWriter w(6, 0, true);
    w.begin_array();
    if (config_.detector == Detector::kIr) {
      ir_.detect(gray, {}, beacons_);
      detect_ms_ = static_cast<double>(monotonic_now_ns() - t0) / 1e6;
      draw_ir(img, w, stamp_ns);
    } else {
      aruco_.detect(gray, {}, markers_);
      detect_ms_ = static_cast<double>(monotonic_now_ns() - t0) / 1e6;
      draw_aruco(img, w, stamp_ns);
    }
    w.end_array();
    detections_ = w.take();
    draw_tracks(img, stamp_ns);
    ++frames_;
    if (last_stamp_ns_ != 0 && stamp_ns > last_stamp_ns_) {
      const double fps = 1e9 / static_cast<double>(stamp_ns - last_stamp_ns_);
      fps_ = fps_ == 0 ? fps : 0.9 * fps_ + 0.1 * fps;
    }
    last_stamp_ns_ = stamp_ns;
    label(img,
          std::string(camera_key_name(id_)) + "  " + fmt("%.1f ms", detect_ms_) + "  " + fmt("%.1f Hz", fps_),
          {8, 20}, 0.55);
    std::vector<std::uint8_t> out;
    cv::imencode(".jpg", img, out, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality_});
    auto jpeg = std::make_shared<const std::vector<std::uint8_t>>(std::move(out));
    {
      std::lock_guard lock(mutex_);
      jpeg_ = std::move(jpeg);
    }
    publish_status("streaming");
  }

  /// This frame's detections through the people tracker, as the daemon's would see them with the robot
  /// standing: each track's id by the detection it holds ("followed" for the person's, its beacon code
  /// where one is read), and the tracks coasting unseen listed at the top.
  void draw_tracks(cv::Mat& img, TimeNs stamp_ns) {
    tracker_.predict(stamp_ns, {});
    tracker_.update_frame(frame_obs_.data(), frame_obs_count_);
    const tracking::TrackList& list = tracker_.tracks();
    JsonWriter w(6, 0, true);
    w.begin_array();
    std::string coasting;
    for (std::size_t i = 0; i < list.count; ++i) {
      const tracking::PersonTrack& t = list.tracks[i];
      char id[32];
      std::snprintf(id, sizeof id, "#%u%s", static_cast<unsigned>(t.id), t.followed ? " followed" : "");
      std::string name = id;
      if (t.code != tracking::BeaconCode::kUnknown) name += std::string(" code ") + beacon_code_name(t.code);
      w.begin_object().field("id", static_cast<std::int64_t>(t.id)).field("followed", t.followed);
      w.field("range_m", std::hypot(t.x_m, t.y_m)).field("bearing_rad", std::atan2(t.y_m, t.x_m));
      if (t.code != tracking::BeaconCode::kUnknown) w.field("code", beacon_code_name(t.code));
      w.end_object();
      // The detection of this frame nearest the track, within half a metre, carries its label.
      std::size_t best = frame_obs_count_;
      double best_d = 0.5;
      for (std::size_t k = 0; k < frame_obs_count_; ++k) {
        const TargetCandidate& c = frame_obs_[k].candidates[0];
        const double d = std::hypot(c.x_m - t.x_m, c.y_m - t.y_m);
        if (d < best_d) best = k, best_d = d;
      }
      if (best < frame_obs_count_) {
        label(img, name, to_px(frame_anchor_[best]) + cv::Point(-10, -18), 0.5);
      } else {
        coasting += (coasting.empty() ? "" : ", ") + name + fmt(" %.2f m", std::hypot(t.x_m, t.y_m));
      }
    }
    w.end_array();
    tracks_ = w.take();
    if (!coasting.empty()) label(img, "unseen: " + coasting, {8, 44}, 0.45);
    frame_obs_count_ = 0;
  }

  void keep_for_tracker(const TargetObservation& obs, cv::Point2f anchor) {
    if (frame_obs_count_ >= frame_obs_.size()) return;
    frame_obs_[frame_obs_count_] = obs;
    frame_anchor_[frame_obs_count_++] = anchor;
  }

  /// Range and bearing in the base frame, as the tracker gets them, and the detection's image points.
  void write_observation(JsonWriter& w, const TargetObservation& obs, const std::vector<cv::Point2f>& pts,
                         double reprojection_px, int id) {
    const TargetCandidate& c = obs.candidates[0];
    w.begin_object();
    w.field("range_m", std::hypot(static_cast<double>(c.x_m), static_cast<double>(c.y_m)));
    w.field("bearing_rad", std::atan2(static_cast<double>(c.y_m), static_cast<double>(c.x_m)));
    w.field("reprojection_px", reprojection_px);
    if (id >= 0) w.field("marker_id", id);
    w.key("points_px").begin_array();
    for (const auto& p : pts) w.begin_array().fixed(p.x, 1).fixed(p.y, 1).end_array();
    w.end_array();
    w.end_object();
  }

  void draw_range(cv::Mat& img, const TargetObservation& obs, cv::Point at) {
    const TargetCandidate& c = obs.candidates[0];
    const double range = std::hypot(static_cast<double>(c.x_m), static_cast<double>(c.y_m));
    const double bearing = std::atan2(static_cast<double>(c.y_m), static_cast<double>(c.x_m)) * 180.0 / M_PI;
    label(img, fmt("%.2f m", range) + fmt("  %+.1f deg", bearing), at + cv::Point(12, -12), 0.5);
  }

  void draw_ir(cv::Mat& img, JsonWriter& w, TimeNs stamp_ns) {
    for (const auto& b : debug_.rejected_blobs) {
      cv::circle(img, to_px(b.centre), static_cast<int>(b.radius) + 2, kRejectedBlob, 1, cv::LINE_AA);
    }
    for (const auto& b : ir_.blobs()) {
      cv::circle(img, to_px(b.centre), static_cast<int>(std::ceil(b.radius)) + 3, kBlob, 1, cv::LINE_AA);
    }
    std::size_t drawn = 0, labelled = 0;
    for (const auto& t : debug_.triangles) {
      if (t.verdict == perception::TriangleVerdict::kDetected) continue;
      if (drawn++ >= kMaxTrianglesDrawn) break;
      const cv::Scalar colour = t.verdict == perception::TriangleVerdict::kNoPose ? kNoPose : kRejected;
      std::vector<cv::Point> poly = {to_px(t.points_px[0]), to_px(t.points_px[1]), to_px(t.points_px[2])};
      cv::polylines(img, poly, true, colour, 1, cv::LINE_AA);
      if (labelled++ < kMaxTriangleLabels) {
        const cv::Point2f c = (t.points_px[0] + t.points_px[1] + t.points_px[2]) * (1.0f / 3.0f);
        label(img, perception::triangle_verdict_name(t.verdict), to_px(c), 0.35);
      }
    }
    for (std::size_t i = 0; i < beacons_.size(); ++i) {
      const perception::BeaconDetection& d = beacons_[i];
      std::vector<cv::Point> poly = {to_px(d.points_px[0]), to_px(d.points_px[1]), to_px(d.points_px[2])};
      cv::polylines(img, poly, true, kBeacon, i == 0 ? 2 : 1, cv::LINE_AA);
      if (TargetObservation o; builder_.from_beacon(d, stamp_ns, o)) keep_for_tracker(o, d.points_px[0]);
      if (i != 0) continue;
      // The chosen pose's axes, 10 cm long: x red, y green, z blue (OpenCV's convention).
      const perception::PoseSolution& p = d.poses[0];
      Eigen::Vector2d o;
      if (camera_.project(p.translation, o)) {
        for (int a = 0; a < 3; ++a) {
          Eigen::Vector2d e;
          if (!camera_.project(p.translation + 0.1 * p.rotation.col(a), e)) continue;
          const cv::Scalar colour = a == 0   ? cv::Scalar(0, 0, 255)
                                    : a == 1 ? cv::Scalar(0, 200, 0)
                                             : cv::Scalar(255, 0, 0);
          cv::line(img, {static_cast<int>(o.x()), static_cast<int>(o.y())},
                   {static_cast<int>(e.x()), static_cast<int>(e.y())}, colour, 1, cv::LINE_AA);
        }
      }
      TargetObservation obs;
      if (builder_.from_beacon(d, stamp_ns, obs)) {
        draw_range(img, obs, to_px(d.points_px[2]));
        write_observation(w, obs, {d.points_px.begin(), d.points_px.end()}, d.reprojection_px, -1);
      }
    }
    const perception::IrStats& s = ir_.stats();
    label(img,
          std::to_string(s.blobs) + " blobs, " + std::to_string(s.triangles_tested) + " triangles, " +
              std::to_string(s.triangles_passed) + " passed, " + std::to_string(beacons_.size()) +
              " beacon(s)",
          {8, img.rows - 10});
    blobs_ = s.blobs;
    triangles_ = s.triangles_tested;
  }

  void draw_aruco(cv::Mat& img, JsonWriter& w, TimeNs stamp_ns) {
    const cv::Point2f origin = aruco_.rejected_origin();
    std::size_t drawn = 0;
    for (const auto& r : aruco_.rejected()) {
      if (drawn++ >= kMaxTrianglesDrawn) break;
      std::vector<cv::Point> poly;
      for (const auto& p : r) poly.push_back(to_px(p + origin));
      cv::polylines(img, poly, true, kRejected, 1, cv::LINE_AA);
    }
    for (const perception::MarkerDetection& m : markers_) {
      std::vector<cv::Point> poly;
      for (const auto& p : m.corners_px) poly.push_back(to_px(p));
      cv::polylines(img, poly, true, kBeacon, 2, cv::LINE_AA);
      label(img, "id " + std::to_string(m.id), to_px(m.corners_px[0]) + cv::Point(0, -6));
      TargetObservation obs;
      if (builder_.from_marker(m, stamp_ns, obs)) {
        keep_for_tracker(obs, m.corners_px[0]);
        draw_range(img, obs, to_px(m.corners_px[2]));
        write_observation(w, obs, {m.corners_px.begin(), m.corners_px.end()}, m.reprojection_px, m.id);
      }
    }
    label(img,
          std::to_string(aruco_.rejected().size()) + " rejected squares, " + std::to_string(markers_.size()) +
              " marker(s)",
          {8, img.rows - 10});
    blobs_ = 0;
    triangles_ = static_cast<int>(aruco_.rejected().size());
  }

  void publish_status(const char* state) {
    JsonWriter w(6, 0, true);
    w.begin_object();
    w.field("camera", camera_key_name(id_)).field("device", port_.description).field("state", state);
    if (!error_.empty()) w.field("error", error_);
    w.field("frames", frames_)
        .field("corrupt", corrupt_)
        .field("fps_hz", fps_)
        .field("detect_ms", detect_ms_);
    w.field("blobs", blobs_).field("candidates", triangles_);
    w.key("detections").raw(detections_.empty() ? "[]" : detections_);
    w.key("tracks").raw(tracks_.empty() ? "[]" : tracks_);
    w.end_object();
    std::lock_guard lock(mutex_);
    status_ = w.take();
  }

  CameraId id_;
  const Config& config_;
  runtime::VideoPort port_;
  perception::CameraModel camera_;
  perception::IrBeaconDetector ir_;
  perception::ArucoDetector aruco_;
  perception::ObservationBuilder builder_;
  int jpeg_quality_;
  std::atomic<bool> running_{true};
  std::thread thread_;
  // The camera thread's own.
  perception::IrDebug debug_;
  std::vector<perception::BeaconDetection> beacons_;
  std::vector<perception::MarkerDetection> markers_;
  std::string error_, detections_, tracks_;
  tracking::PeopleTracker tracker_;
  std::array<TargetObservation, 8> frame_obs_{};
  std::array<cv::Point2f, 8> frame_anchor_{};
  std::size_t frame_obs_count_ = 0;
  std::uint64_t frames_ = 0, corrupt_ = 0;
  double fps_ = 0, detect_ms_ = 0;
  int blobs_ = 0, triangles_ = 0;
  TimeNs last_stamp_ns_ = 0;
  // Shared with the server's threads.
  mutable std::mutex mutex_;
  std::shared_ptr<const std::vector<std::uint8_t>> jpeg_;
  std::string status_;
};

/// The detector's config keys and each camera's, as the page lists them.
std::string config_json(const Config& config) {
  const std::string section = config.detector == Detector::kIr ? "beacon." : "aruco.";
  JsonWriter w(6, 0, true);
  w.begin_array();
  for (const KeySpec& k : config_schema()) {
    if (!k.path.starts_with(section) && k.path != "detector" && !k.path.starts_with("cameras.")) continue;
    w.begin_object().field("key", k.path).field("value", key_value_text(k, config)).field("unit", k.unit);
    w.end_object();
  }
  w.end_array();
  return w.take();
}

constexpr const char* kPage = R"html(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>followd view</title>
<style>
 body { margin: 0; background: #2b3a5c; color: #e8ecf4; font: 13px sans-serif; }
 header { position: absolute; left: 0; top: 0; height: 40px; width: 1320px; line-height: 40px; padding-left: 8px; }
 .pane { position: absolute; top: 40px; width: 640px; }
 .pane img { display: block; width: 640px; height: 480px; background: #2b3a5c; }
 #front { left: 0; } #rear { left: 660px; }
 .status { padding: 4px 2px; min-height: 36px; white-space: pre-wrap; font-family: monospace; }
 #config { position: absolute; left: 0; top: 580px; width: 1300px; padding: 8px; }
 table { border-collapse: collapse; } td { padding: 1px 12px 1px 0; font-family: monospace; }
 .k { color: #9fb3d9; }
</style></head><body>
<header>followd view &mdash; <span id="detector"></span> &mdash; green: detection (axes x red, y green, z blue);
 yellow: blob; grey: blob too large; red: rejected (label: the constraint); orange: no pose fits</header>
<div class="pane" id="front"><img id="img-front" src="/frame/front.jpg" alt="front camera"><div class="status" id="st-front"></div></div>
<div class="pane" id="rear"><img id="img-rear" src="/frame/rear.jpg" alt="rear camera"><div class="status" id="st-rear"></div></div>
<div id="config"><table id="keys"></table></div>
<script>
"use strict";
let n = 0;
for (const id of ["front", "rear"]) {
  const img = document.getElementById("img-" + id);
  const again = () => setTimeout(() => { img.src = "/frame/" + id + ".jpg?n=" + (++n); }, 100);
  img.onload = again;
  img.onerror = () => setTimeout(() => { img.src = "/frame/" + id + ".jpg?n=" + (++n); }, 1000);
}
function show(s) {
  const el = document.getElementById("st-" + s.camera);
  if (!el) return;
  let t = s.device + "\n" + s.state + (s.error ? ": " + s.error : "") + "  " + s.frames + " frames  " +
          s.fps_hz.toFixed(1) + " Hz  detect " + s.detect_ms.toFixed(1) + " ms";
  for (const d of s.detections)
    t += "\n  range " + d.range_m.toFixed(2) + " m  bearing " + (d.bearing_rad * 180 / Math.PI).toFixed(1) +
         " deg  reprojection " + d.reprojection_px.toFixed(2) + " px" + (d.marker_id !== undefined ? "  id " + d.marker_id : "");
  el.textContent = t;
}
let keysShown = false;
async function poll() {
  try {
    const r = await fetch("/status.json");
    const s = await r.json();
    document.getElementById("detector").textContent = "detector " + s.detector;
    for (const c of s.cameras) show(c);
    if (!keysShown) {
      const table = document.getElementById("keys");
      for (const k of s.config) {
        const row = table.insertRow();
        row.insertCell().textContent = k.key; row.cells[0].className = "k";
        row.insertCell().textContent = k.value + (k.unit ? " " + k.unit : "");
      }
      keysShown = true;
    }
  } catch (e) {}
  setTimeout(poll, 500);
}
poll();
</script></body></html>
)html";

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

Status parse_bind(const std::string& text, ViewOptions& options) {
  const auto colon = text.rfind(':');
  std::string host = colon == std::string::npos ? text : text.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (colon != std::string::npos) {
    const std::string port = text.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || p < 0 || p > 65535) {
      return make_error(Errc::kInvalidArgument, "--bind: '" + port + "' is not a port (0 to 65535)");
    }
    options.port = static_cast<int>(p);
  }
  if (!host.empty()) options.host = host;
  return {};
}

Status run_view(const Config& config, runtime::DeviceFactory& devices, const ViewOptions& options,
                const std::function<void(const std::string& url)>& on_listening,
                const std::function<bool()>& stop) {
  Logger log("view");
  Mailbox<kobuki::KobukiSnapshot> still;  // the robot does not move while it is viewed
  devices.begin(monotonic_now_ns(), still);
  std::vector<std::unique_ptr<ViewCamera>> cameras;
  for (const CameraId id : kCameraIds) {
    const CameraConfig& cam = config.camera(id);
    if (cam.device.is_disabled()) continue;
    auto intrinsics = runtime::camera_intrinsics(id, cam);
    if (!intrinsics) return intrinsics.error();
    auto port = devices.video(id, config, *intrinsics);
    if (!port) return port.error();
    cameras.push_back(
        std::make_unique<ViewCamera>(id, config, std::move(*port), *intrinsics, options.jpeg_quality));
  }
  const std::string keys = config_json(config);
  httplib::Server server;
  server.set_payload_max_length(kMaxRequestBody);
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  server.Get("/",
             [](const httplib::Request&, httplib::Response& res) { res.set_content(kPage, "text/html"); });
  server.Get("/status.json", [&](const httplib::Request&, httplib::Response& res) {
    std::string body = std::string("{\"detector\":\"") + detector_name(config.detector) + "\",\"cameras\":[";
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      if (i) body += ",";
      body += cameras[i]->status();
    }
    body += "],\"config\":" + keys + "}";
    res.set_header("Cache-Control", "no-store");
    res.set_content(body, "application/json");
  });
  server.Get(R"(/frame/(front|rear)\.jpg)", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string which = req.matches[1];
    for (const auto& camera : cameras) {
      if (which != camera_key_name(camera->id())) continue;
      auto jpeg = camera->jpeg();
      if (!jpeg) {
        res.status = 503;
        res.set_content("no frame yet\n", "text/plain");
        return;
      }
      res.set_header("Cache-Control", "no-store");
      res.set_content(reinterpret_cast<const char*>(jpeg->data()), jpeg->size(), "image/jpeg");
      return;
    }
    res.status = 404;
    res.set_content("camera disabled\n", "text/plain");
  });
  // Read-only: every other method on any path is refused.
  const auto refuse = [](const httplib::Request&, httplib::Response& res) {
    res.status = 405;
    res.set_header("Allow", "GET, HEAD");
    res.set_content("read-only: GET only\n", "text/plain");
  };
  server.Post(".*", refuse);
  server.Put(".*", refuse);
  server.Patch(".*", refuse);
  server.Delete(".*", refuse);
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) res.set_content(std::to_string(res.status) + "\n", "text/plain");
  });
  server.set_exception_handler(
      [&log](const httplib::Request& req, httplib::Response& res, std::exception_ptr) {
        log.warn("request %s %s failed", req.method.c_str(), req.path.c_str());
        res.status = 500;
      });

  int port = options.port;
  if (port == 0) {
    port = server.bind_to_any_port(options.host);
    if (port < 0) return make_error(Errc::kIo, "cannot bind " + options.host + " to any port");
  } else if (!server.bind_to_port(options.host, port)) {
    return make_error(Errc::kIo, "cannot bind " + options.host + ":" + std::to_string(port) +
                                     " (in use, or not an address of this machine?)");
  }
  if (!is_loopback(options.host)) {
    log.warn("serving on %s, not loopback: anyone who can reach this address sees the cameras",
             options.host.c_str());
  }
  for (auto& c : cameras) c->start();
  const auto stop_devices = [&] {
    for (auto& c : cameras) c->stop();
    devices.stop();
  };
  std::atomic<bool> listen_returned{false};
  std::thread listener([&server, &listen_returned] {
    server.listen_after_bind();
    listen_returned = true;
  });
  // Server::stop() does nothing until the listener runs: a stop asked for before then (a short --duration, a
  // signal at once) would leave it listening for ever.
  while (!server.is_running() && !listen_returned) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!server.is_running()) {
    listener.join();
    stop_devices();
    return make_error(Errc::kIo, "the HTTP server on " + options.host + ":" + std::to_string(port) +
                                     " stopped as it started");
  }
  const bool v6 = options.host.find(':') != std::string::npos;
  std::string url = "http://";
  if (v6) url += "[";
  url += options.host;
  if (v6) url += "]";
  url += ":";
  url += std::to_string(port);
  url += "/";
  on_listening(url);
  while (!stop()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop();
  listener.join();
  stop_devices();
  return {};
}

}  // namespace followd::app
