// SPDX-License-Identifier: Apache-2.0
// A flight recording through the frame processing and the control tick again.
#include "app/replay.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <vector>

#include "app/run_report.hpp"
#include "core/json.hpp"
#include "record/foxglove.hpp"
#include "record/mcap_file.hpp"
#include "record/mcap_reader.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/devices.hpp"
#include "runtime/frame_processor.hpp"
#include "runtime/record_json.hpp"
#include "runtime/telemetry.hpp"
#include "sim/world.hpp"

namespace followd::app {
namespace {

using runtime::RecordedFrame;
using runtime::RecordedTick;

// A tick runs once the recording has gone this far past it: every frame processed before it is in by then
// (a frame is stamped at its capture, before its processing and the tick that applies it).
constexpr TimeNs kLookaheadNs = 500 * kNsPerMs;
// A replayed frame whose observations the robot applied in no tick waits this many ticks for one.
constexpr std::uint64_t kUnappliedTicks = 100;

struct Key {
  int camera = 0;
  std::uint64_t seq = 0;
  auto operator<=>(const Key&) const = default;
};

struct StampKey {
  int camera = 0;
  TimeNs stamp_ns = 0;
  auto operator<=>(const StampKey&) const = default;
};

struct Image {
  std::string format;
  std::vector<std::uint8_t> bytes;
};

struct ReadyFrame {
  RecordedFrame place;
  Image image;
};

struct Staged {
  std::uint64_t after_tick = 0;
  std::vector<TargetObservation> found;
};

bool same(const TargetObservation& a, const TargetObservation& b) {
  if (a.stamp_ns != b.stamp_ns || a.camera != b.camera || a.detector != b.detector ||
      a.quality != b.quality || a.count != b.count || a.frame_seq != b.frame_seq ||
      a.identity != b.identity || a.apex_dark != b.apex_dark)
    return false;
  for (std::size_t i = 0; i < a.count && i < kMaxCandidates; ++i) {
    const TargetCandidate &p = a.candidates[i], &q = b.candidates[i];
    if (p.x_m != q.x_m || p.y_m != q.y_m || p.reprojection_px != q.reprojection_px) return false;
  }
  return true;
}

std::string describe(const std::vector<TargetObservation>& found) {
  if (found.empty()) return "none";
  std::string s;
  for (const TargetObservation& o : found) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "%s%.3f m at %+.3f rad", s.empty() ? "" : ", ",
                  std::hypot(o.candidates[0].x_m, o.candidates[0].y_m),
                  std::atan2(o.candidates[0].y_m, o.candidates[0].x_m));
    s += buf;
  }
  return s;
}

// The image of a foxglove.CompressedImage the recorder wrote: its format and its bytes.
bool image_of(std::string_view json, Image& out) {
  auto field = [&](std::string_view name) -> std::string_view {
    std::string key = "\"";
    key += name;
    key += "\":\"";
    const std::size_t at = json.find(key);
    if (at == std::string_view::npos) return {};
    const std::size_t from = at + key.size();
    const std::size_t to = json.find('"', from);
    return to == std::string_view::npos ? std::string_view() : json.substr(from, to - from);
  };
  out.format = std::string(field("format"));
  return (out.format == "png" || out.format == "jpeg") && record::decode_base64(field("data"), out.bytes) &&
         !out.bytes.empty();
}

class Replayer {
 public:
  Replayer(const Config& config, const ReplayOptions& o, std::FILE* out)
      : config_(config),
        options_(o),
        out_(out),
        loop_(config, [this] { return now_ns_; }),
        nowhere_(sim::Scenario{}),
        recorded_measures_(nowhere_, config.follower),
        replayed_measures_(nowhere_, config.follower) {}

  Status open() {
    for (const CameraId id : kCameraIds) {
      const CameraConfig& cam = config_.camera(id);
      if (cam.device.is_disabled()) continue;
      const auto c = static_cast<std::size_t>(id);
      perception::Intrinsics lens;
      if (options_.intrinsics[c]) {
        lens = *options_.intrinsics[c];
      } else {
        auto k = runtime::camera_intrinsics(id, cam);
        if (!k) return k.error();
        lens = *k;
      }
      processors_[c] = std::make_unique<runtime::FrameProcessor>(id, config_, lens, loop_);
    }
    if (!options_.out_path.empty()) {
      if (auto st = out_file_.open(options_.out_path + ".part"); !st) return st;
      const std::uint16_t tick =
          out_file_.add_schema("followd.Tick", R"({"title":"followd.Tick","type":"object"})");
      const std::uint16_t obs =
          out_file_.add_schema("followd.Observation", R"({"title":"followd.Observation","type":"object"})");
      const std::uint16_t diff =
          out_file_.add_schema("followd.ReplayDiff", R"({"title":"followd.ReplayDiff","type":"object"})");
      out_follow_ = out_file_.add_channel("/follow", tick);
      out_recorded_follow_ = out_file_.add_channel("/recorded/follow", tick);
      out_detections_ = out_file_.add_channel("/detections", obs);
      out_recorded_detections_ = out_file_.add_channel("/recorded/detections", obs);
      out_diff_ = out_file_.add_channel("/replay/diff", diff);
      std::map<std::string, std::string> cfg;
      for (const KeySpec& k : config_schema()) cfg[k.path] = key_value_text(k, config_);
      if (auto st = out_file_.metadata("config", cfg); !st) return st;
      if (auto st = out_file_.metadata("replay", {{"recording", options_.path}}); !st) return st;
    }
    return {};
  }

  void message(std::string_view topic, TimeNs stamp_ns, std::string_view data) {
    if (!problem_.empty()) return;
    if (topic == "/replay/tick") {
      auto t = runtime::replay_tick_from_json(data);
      if (!t) return fail(topic, stamp_ns, t.error().message);
      ticks_.push_back(std::move(*t));
    } else if (topic == "/replay/frame") {
      auto f = runtime::replay_frame_from_json(data);
      if (!f) return fail(topic, stamp_ns, f.error().message);
      const StampKey k{static_cast<int>(f->camera), f->stamp_ns};
      places_[k] = *f;
      pair(k);
    } else if (topic == "/camera/front" || topic == "/camera/rear") {
      Image image;
      if (!image_of(data, image)) return fail(topic, stamp_ns, "not a PNG or JPEG image the recorder wrote");
      const StampKey k{topic == "/camera/rear" ? 1 : 0, stamp_ns};
      images_[k] = std::move(image);
      pair(k);
    } else if (topic == "/detections") {
      auto o = runtime::observation_from_json(data);
      if (!o) return fail(topic, stamp_ns, o.error().message);
      recorded_[{static_cast<int>(o->camera), o->frame_seq}].push_back(*o);
      write_out(out_recorded_detections_, stamp_ns, data);
    } else if (topic == "/follow") {
      write_out(out_recorded_follow_, stamp_ns, data);
    }
    advance(stamp_ns);
  }

  Result<ReplayFigures> finish() {
    advance(std::numeric_limits<TimeNs>::max());
    // Frames after the last tick: their detections are still compared.
    process_frames(std::numeric_limits<std::uint64_t>::max());
    if (out_file_.is_open()) {
      Status st = out_file_.close();
      std::error_code ec;
      if (st) std::filesystem::rename(options_.out_path + ".part", options_.out_path, ec);
      if (st && ec) st = Error{Errc::kIo, options_.out_path + ": cannot rename into place: " + ec.message()};
      if (!st && problem_.empty()) problem_ = st.error().message;
    }
    if (!problem_.empty()) return Error{Errc::kInvalidArgument, options_.path + ": " + problem_};
    figures_.recorded = measures_of(recorded_measures_);
    figures_.replayed = measures_of(replayed_measures_);
    if (figures_.ticks == 0) {
      return Error{Errc::kInvalidArgument,
                   options_.path + ": no /replay/tick messages: not a recording followd can replay"};
    }
    return figures_;
  }

 private:
  void fail(std::string_view topic, TimeNs stamp_ns, const std::string& what) {
    char at[64];
    std::snprintf(at, sizeof at, " message at %.3f s: ", ns_to_s(stamp_ns));
    problem_ = topic;
    problem_ += at;
    problem_ += what;
  }

  void write_out(std::uint16_t channel, TimeNs stamp_ns, std::string_view json) {
    if (!out_file_.is_open() || !problem_.empty()) return;
    if (auto st = out_file_.write(channel, stamp_ns, json); !st) problem_ = st.error().message;
  }

  void pair(const StampKey& k) {
    const auto p = places_.find(k);
    const auto i = images_.find(k);
    if (p == places_.end() || i == images_.end()) return;
    ready_[static_cast<std::size_t>(k.camera)].push_back({p->second, std::move(i->second)});
    places_.erase(p);
    images_.erase(i);
  }

  void advance(TimeNs stream_ns) {
    while (!ticks_.empty() && problem_.empty() &&
           (stream_ns == std::numeric_limits<TimeNs>::max() ||
            ticks_.front().in.now_ns + kLookaheadNs < stream_ns)) {
      run_tick(ticks_.front());
      ticks_.pop_front();
    }
    // An image without its place (the place was dropped) cannot be put among the ticks.
    std::erase_if(images_, [&](const auto& e) { return e.first.stamp_ns + 4 * kLookaheadNs < stream_ns; });
  }

  // Every frame the robot processed before tick `before` (its record was older), in each camera's order.
  void process_frames(std::uint64_t before) {
    for (std::size_t c = 0; c < ready_.size(); ++c) {
      auto& q = ready_[c];
      while (!q.empty() && q.front().place.after_tick < before) {
        process(q.front());
        q.pop_front();
      }
    }
    // A place without its image: the recording lacks the frame (it was dropped); its recorded observations
    // stand in for it.
    for (auto it = places_.begin(); it != places_.end();) {
      if (it->second.after_tick < before) {
        ++figures_.cameras[static_cast<std::size_t>(it->first.camera)].missing;
        it = places_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void process(ReadyFrame& f) {
    const auto c = static_cast<std::size_t>(f.place.camera);
    runtime::FrameProcessor* p = processors_[c].get();
    if (p == nullptr) {
      ++figures_.cameras[c].missing;
      return;
    }
    bool taken = false;
    if (f.image.format == "png") {
      const cv::Mat gray = cv::imdecode(f.image.bytes, cv::IMREAD_GRAYSCALE);
      if (!gray.empty()) {
        (void)p->process(gray, f.place.stamp_ns, f.place.seq);
        taken = true;
      }
    } else {
      const CameraConfig& cam = config_.camera(f.place.camera);
      v4l2::EncodedFrame frame;
      if (frame.reset(V4L2_PIX_FMT_MJPEG, static_cast<int>(cam.width_px), static_cast<int>(cam.height_px), 0,
                      f.image.bytes.data(), f.image.bytes.size())) {
        (void)p->process(frame, f.place.stamp_ns, f.place.seq);
        taken = true;
      }
    }
    ReplayCamera& fig = figures_.cameras[c];
    const Key key{static_cast<int>(c), f.place.seq};
    Staged staged{f.place.after_tick, {}};
    TargetObservation o;
    while (loop_.detections().pop(o)) staged.found.push_back(o);
    if (!taken) {
      ++fig.missing;
      return;
    }
    ++fig.frames;
    const auto rec = recorded_.find(key);
    static const std::vector<TargetObservation> kNone;
    const std::vector<TargetObservation>& was = rec == recorded_.end() ? kNone : rec->second;
    if (!was.empty() || !staged.found.empty()) {
      ++fig.detected;
      const bool equal =
          was.size() == staged.found.size() && std::equal(was.begin(), was.end(), staged.found.begin(), same);
      if (equal) {
        ++fig.identical;
      } else {
        if (was.empty()) {
          ++fig.replayed_only;
        } else if (staged.found.empty()) {
          ++fig.recorded_only;
        } else {
          ++fig.differ;
        }
        if (frame_lines_++ < options_.max_lines) {
          std::fprintf(out_, "  %9.3f s  %s frame %llu: recorded %s; replayed %s\n",
                       seconds(f.place.stamp_ns), camera_key_name(f.place.camera),
                       static_cast<unsigned long long>(f.place.seq), describe(was).c_str(),
                       describe(staged.found).c_str());
        }
      }
    }
    for (const TargetObservation& s : staged.found)
      write_out(out_detections_, s.stamp_ns, runtime::observation_json(s));
    replayed_.insert(key);
    staged_[key] = std::move(staged);
  }

  double seconds(TimeNs t) const { return ns_to_s(t - start_ns_); }

  void run_tick(const RecordedTick& t) {
    if (!begun_) {
      begun_ = true;
      start_ns_ = t.in.start_ns;
      loop_.begin(t.in.start_ns);
      figures_.from_s = seconds(t.in.now_ns);
    }
    now_ns_ = t.in.now_ns;
    if (options_.reload && figures_.reloaded_at_s < 0 && seconds(t.in.now_ns) >= options_.reload_at_s) {
      // As the daemon's reload: the control loop takes the tunables on this tick, each camera on its next
      // frame.
      loop_.publish(*options_.reload);
      figures_.reloaded_at_s = seconds(t.in.now_ns);
    }
    process_frames(t.seq);
    // The observations the robot applied in this tick, frame by frame: replayed where the frame was, as
    // recorded where the recording lacks it.
    std::vector<TargetObservation> apply;
    std::set<Key> done;
    for (const runtime::AppliedFrame& a : t.applied) {
      const Key key{static_cast<int>(a.camera), a.frame_seq};
      ++figures_.recorded_observations;
      if (!done.insert(key).second) continue;
      if (const auto s = staged_.find(key); s != staged_.end()) {
        apply.insert(apply.end(), s->second.found.begin(), s->second.found.end());
        staged_.erase(s);
      } else if (!replayed_.contains(key)) {
        if (const auto r = recorded_.find(key); r != recorded_.end()) {
          apply.insert(apply.end(), r->second.begin(), r->second.end());
          figures_.stand_ins += r->second.size();
        }
      }
      recorded_.erase(key);
    }
    // Frames the robot found nothing in but the replay did: the first tick after their processing takes them.
    for (auto it = staged_.begin(); it != staged_.end();) {
      const bool robot_found = recorded_.contains(it->first);
      if (!robot_found && it->second.after_tick < t.seq) {
        apply.insert(apply.end(), it->second.found.begin(), it->second.found.end());
        it = staged_.erase(it);
      } else if (robot_found && it->second.after_tick + kUnappliedTicks < t.seq) {
        ++figures_.unapplied_frames;
        it = staged_.erase(it);
      } else {
        ++it;
      }
    }
    for (const TargetObservation& o : apply) (void)loop_.detections().push(o);
    figures_.replayed_observations += apply.size();
    loop_.replay(t.in);
    (void)loop_.drain_log();
    const runtime::TickRecord rec = loop_.records().load();
    compare(t, rec);
    // Memory: what the ticks to come can still need.
    std::erase_if(replayed_, [&](const Key& k) { return !staged_.contains(k) && !recorded_.contains(k); });
    std::erase_if(recorded_, [&](const auto& e) {
      return !e.second.empty() && e.second.front().stamp_ns + 10 * kLookaheadNs < t.in.now_ns;
    });
  }

  // A run's measures on the ticks, one sample in each kSampleS as a simulated run takes them: what needs the
  // world (distances, whom the track sat on, the person's stops) is not known here and not reported.
  static RunSample sample_of(double t_s, control::FollowerState state, const control::VelocityCommand& c,
                             bool tracked, std::uint32_t follow_hold, std::uint64_t switches,
                             const kobuki::Pose2d& pose) {
    RunSample s;
    s.t_s = t_s;
    s.state = state;
    s.command_v_mps = c.v_mps;
    s.command_w_radps = c.w_radps;
    s.tracked = tracked;
    s.visible = true;  // the tracked figure is then of every tick
    s.follow_hold_changes = follow_hold;
    s.identity_switches = switches;
    s.robot_x = pose.x_m, s.robot_y = pose.y_m, s.robot_yaw = pose.yaw_rad;
    s.distance_m = std::numeric_limits<double>::quiet_NaN();
    return s;
  }

  static ReplayMeasures measures_of(const RunMeasures& m) {
    const RunReport r = m.report(0);
    return {r.tracked_fraction,  r.time_lost_s,       r.follow_hold_changes,
            r.identity_switches, r.max_command_v_mps, r.max_command_w_radps};
  }

  void compare(const RecordedTick& t, const runtime::TickRecord& rec) {
    ReplayFigures& f = figures_;
    ++f.ticks;
    if (const double ts = seconds(t.in.now_ns); ts + 1e-9 >= next_sample_s_) {
      next_sample_s_ = (next_sample_s_ < 0 ? ts : next_sample_s_) + kSampleS;
      recorded_measures_.add(sample_of(ts, t.state, t.command, t.tracked, t.follow_hold_changes,
                                       t.identity_switches, t.in.base.pose));
      replayed_measures_.add(sample_of(ts, rec.state, rec.command, rec.estimate.valid(),
                                       rec.follow_hold_changes, rec.identity_switches, t.in.base.pose));
    }
    f.to_s = seconds(t.in.now_ns);
    const double dv = std::abs(rec.command.v_mps - t.command.v_mps);
    const double dw = std::abs(rec.command.w_radps - t.command.w_radps);
    f.max_dv_mps = std::max(f.max_dv_mps, dv);
    f.max_dw_radps = std::max(f.max_dw_radps, dw);
    const bool equal = dv <= options_.tolerance && dw <= options_.tolerance;
    f.commands_equal += equal ? 1 : 0;
    const bool state_same = rec.state == t.state;
    f.states_differ += state_same ? 0 : 1;
    f.reasons_differ += rec.safety_reasons == t.safety_reasons ? 0 : 1;
    ++f.recorded_states[control::follower_state_name(t.state)];
    ++f.replayed_states[control::follower_state_name(rec.state)];
    if ((!equal || !state_same) && f.first_difference_s < 0) f.first_difference_s = seconds(t.in.now_ns);
    if ((!equal || !state_same) && tick_lines_++ < options_.max_lines) {
      std::fprintf(out_, "  %9.3f s  tick %llu: command %.4f m/s, %.4f rad/s %s -> %.4f m/s, %.4f rad/s %s\n",
                   seconds(t.in.now_ns), static_cast<unsigned long long>(t.seq), t.command.v_mps,
                   t.command.w_radps, control::follower_state_name(t.state), rec.command.v_mps,
                   rec.command.w_radps, control::follower_state_name(rec.state));
    }
    if (out_file_.is_open()) {
      write_out(
          out_follow_, t.in.now_ns,
          runtime::telemetry_line({rec, t.in.base.pose.x_m, t.in.base.pose.y_m, t.in.base.pose.yaw_rad}, 0));
      JsonWriter w(17, 0, true);
      w.begin_object().field("t_s", seconds(t.in.now_ns)).field("seq", t.seq);
      w.key("recorded").begin_object().field("v_mps", t.command.v_mps).field("w_radps", t.command.w_radps);
      w.field("state", control::follower_state_name(t.state)).field("reasons", t.safety_reasons).end_object();
      w.key("replayed")
          .begin_object()
          .field("v_mps", rec.command.v_mps)
          .field("w_radps", rec.command.w_radps);
      w.field("state", control::follower_state_name(rec.state))
          .field("reasons", rec.safety_reasons)
          .end_object();
      w.field("dv_mps", rec.command.v_mps - t.command.v_mps)
          .field("dw_radps", rec.command.w_radps - t.command.w_radps);
      w.field("same", equal && state_same).end_object();
      write_out(out_diff_, t.in.now_ns, w.str());
    }
  }

  const Config& config_;
  const ReplayOptions& options_;
  std::FILE* out_;
  TimeNs now_ns_ = 0, start_ns_ = 0;
  bool begun_ = false;
  runtime::ControlLoop loop_;
  std::array<std::unique_ptr<runtime::FrameProcessor>, 2> processors_;
  std::deque<RecordedTick> ticks_;
  std::map<StampKey, RecordedFrame> places_;
  std::map<StampKey, Image> images_;
  std::array<std::deque<ReadyFrame>, 2> ready_;
  std::map<Key, std::vector<TargetObservation>> recorded_;  // the robot's observations, by frame
  std::map<Key, Staged> staged_;                            // the replay's, until a tick applies them
  std::set<Key> replayed_;                                  // frames put through the processing again
  ReplayFigures figures_;
  const sim::World nowhere_;  // the measures' world: none is known
  RunMeasures recorded_measures_, replayed_measures_;
  double next_sample_s_ = -1;
  std::size_t frame_lines_ = 0, tick_lines_ = 0;
  std::string problem_;
  record::McapFile out_file_;
  std::uint16_t out_follow_ = 0, out_recorded_follow_ = 0, out_detections_ = 0, out_recorded_detections_ = 0,
                out_diff_ = 0;
};

}  // namespace

Result<ReplayFigures> replay_recording(const Config& config, const ReplayOptions& options, std::FILE* out) {
  Replayer r(config, options, out);
  if (auto st = r.open(); !st) return st.error();
  const bool copy = !options.out_path.empty();
  const Status read = record::read_messages(
      options.path,
      [&](std::string_view t) {
        return t == "/replay/tick" || t == "/replay/frame" || t == "/camera/front" || t == "/camera/rear" ||
               t == "/detections" || (copy && t == "/follow");
      },
      [&](std::string_view topic, TimeNs stamp_ns, std::string_view data) {
        r.message(topic, stamp_ns, data);
      });
  auto figures = r.finish();
  // A file cut short (the robot lost power while writing) is replayed up to its last complete chunk.
  if (!read && figures) figures->read_problem = read.error().message;
  if (!read && !figures) return read.error();
  return figures;
}

std::string replay_json(const ReplayFigures& f, const ReplayOptions& o) {
  JsonWriter j(9, 2);
  j.begin_object()
      .field("recording", o.path)
      .field("ticks", f.ticks)
      .field("from_s", f.from_s)
      .field("to_s", f.to_s);
  j.key("cameras").begin_object();
  for (const CameraId id : kCameraIds) {
    const ReplayCamera& c = f.cameras[static_cast<std::size_t>(id)];
    j.key(camera_key_name(id)).begin_object().field("frames", c.frames).field("missing", c.missing);
    j.field("detected", c.detected).field("identical", c.identical).field("differ", c.differ);
    j.field("recorded_only", c.recorded_only).field("replayed_only", c.replayed_only).end_object();
  }
  j.end_object();
  j.field("recorded_observations", f.recorded_observations)
      .field("replayed_observations", f.replayed_observations);
  j.field("stand_ins", f.stand_ins);
  j.field("commands_equal", f.commands_equal).field("tolerance", o.tolerance);
  j.field("max_dv_mps", f.max_dv_mps).field("max_dw_radps", f.max_dw_radps);
  j.field("first_difference_s", f.first_difference_s).field("states_differ", f.states_differ);
  j.field("reasons_differ", f.reasons_differ).field("unapplied_frames", f.unapplied_frames);
  j.field("reloaded_at_s", f.reloaded_at_s).field("read_problem", f.read_problem);
  j.key("recorded_states").begin_object();
  for (const auto& [name, n] : f.recorded_states) j.field(name, n);
  j.end_object().key("replayed_states").begin_object();
  for (const auto& [name, n] : f.replayed_states) j.field(name, n);
  j.end_object();
  const bool identical = f.commands_equal == f.ticks && f.states_differ == 0 &&
                         std::all_of(f.cameras.begin(), f.cameras.end(),
                                     [](const ReplayCamera& c) { return c.identical == c.detected; });
  j.key("measures").begin_object();
  for (const auto& [name, m] : {std::pair{"recorded", &f.recorded}, {"replayed", &f.replayed}}) {
    j.key(name).begin_object().field("tracked", m->tracked).field("lost_s", m->lost_s);
    j.field("follow_hold_changes", m->follow_hold_changes).field("identity_switches", m->identity_switches);
    j.field("max_v_mps", m->max_v_mps).field("max_w_radps", m->max_w_radps).end_object();
  }
  j.end_object();
  j.field("identical", identical).end_object();
  return j.take() + "\n";
}

}  // namespace followd::app
