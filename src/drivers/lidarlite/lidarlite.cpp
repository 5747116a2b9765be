// SPDX-License-Identifier: Apache-2.0
// The LIDAR-Lite v3HP state machine.
#include "drivers/lidarlite/lidarlite.hpp"

#include "drivers/lidarlite/lidarlite_registers.hpp"

namespace followd::lidarlite {
namespace {
constexpr TimeNs kPollNs = 200'000;  // between busy polls: 0.2 ms
constexpr TimeNs kFailedBackoffNs = kNsPerSecond;
}  // namespace

LidarLite::LidarLite(hal::I2cBus& bus, const LidarConfig& config)
    : bus_(bus),
      config_(config),
      address_(static_cast<std::uint8_t>(config.address)),
      period_ns_(static_cast<TimeNs>(1e9 / config.rate_hz)),
      timeout_ns_(s_to_ns(config.timeout_s)) {}

Status LidarLite::write(std::uint8_t reg, std::uint8_t value) {
  const std::uint8_t tx[2] = {reg, value};  // one 3-byte transaction, as Garmin requires
  return bus_.transfer(address_, tx, {});
}

Status LidarLite::read(std::uint8_t reg, std::uint8_t* out, std::size_t n) {
  const std::uint8_t tx[1] = {reg};
  return bus_.transfer(address_, tx, {out, n});
}

TimeNs LidarLite::fail(TimeNs now, const Error& e) {
  ++snap_.failures;
  snap_.stamp_ns = now;
  snap_.valid = false;
  if (++failures_in_row_ >= config_.max_failures) {
    log_.warn("%s after %d failures in a row: re-initialising", e.message.c_str(), failures_in_row_);
    snap_.health = Health::kFailed;
    ++snap_.reinits;
    failures_in_row_ = 0;
    state_ = State::kProbe;
    step_ = 0;
    have_previous_ = false;
    snapshot_.store(snap_);
    return now + kFailedBackoffNs;
  }
  if (snap_.health == Health::kOk) snap_.health = Health::kDegraded;
  snapshot_.store(snap_);
  return now + kPollNs;
}

TimeNs LidarLite::poll_busy(TimeNs now, bool& busy) {
  std::uint8_t status = 0;
  if (auto st = read(kStatus, &status, 1); !st) return fail(now, st.error());
  busy = (status & kStatusBusy) != 0;
  if (!busy) {
    busy_since_ns_ = 0;
    return now;
  }
  if (busy_since_ns_ == 0) busy_since_ns_ = now;
  if (now - busy_since_ns_ > timeout_ns_) {  // a stuck busy flag never blocks the bus thread beyond this
    ++snap_.timeouts;
    busy_since_ns_ = 0;
    return fail(now, make_error(Errc::kTimeout, "the LIDAR-Lite stayed busy longer than lidar.timeout_s"));
  }
  return now + kPollNs;
}

TimeNs LidarLite::step(TimeNs now) {
  Status st;
  switch (state_) {
    case State::kProbe: {
      std::uint8_t id[2] = {};
      st = read(kUnitIdHigh, id, 2);
      if (!st) return fail(now, st.error());
      log_.info("LIDAR-Lite v3HP at 0x%02x, unit id %02x%02x, preset %lld", address_, id[0], id[1],
                static_cast<long long>(config_.preset));
      state_ = State::kConfigure;
      step_ = 0;
      return now;
    }
    case State::kConfigure: {
      const auto& p = kPresets[static_cast<std::size_t>(config_.preset)];
      static constexpr std::uint8_t kRegs[4] = {kSigCountVal, kAcqConfig, kRefCountVal, kThresholdBypass};
      st = write(kRegs[step_], p[static_cast<std::size_t>(step_)]);
      if (!st) return fail(now, st.error());
      if (++step_ == 4) {
        acq_config_ = p[1];
        ref_count_ = p[2];
        state_ = State::kRefFilter;
        step_ = 0;
      }
      return now;
    }
    case State::kRefFilter: {
      // Garmin's reference-filter reset: without the filter and with the largest reference count, one
      // measurement; then the preset's values back. Power-on transients are gone after it.
      bool busy = false;
      switch (step_) {
        case 0:
          st = write(kAcqConfig, acq_config_ | kAcqConfigNoRefFilter);
          break;
        case 1:
          st = write(kRefCountVal, 0xFF);
          break;
        case 2:
          st = write(kAcqCommand, kMeasure);
          break;
        case 3: {
          const TimeNs next = poll_busy(now, busy);
          if (busy || next != now) return next;
          break;
        }
        case 4:
          st = write(kAcqConfig, acq_config_);
          break;
        case 5:
          st = write(kRefCountVal, ref_count_);
          break;
        default:
          break;
      }
      if (!st) return fail(now, st.error());
      if (++step_ == 6) {
        state_ = State::kRun;
        snap_.health = Health::kOk;
        failures_in_row_ = 0;
      }
      return now;
    }
    case State::kRun: {
      bool busy = false;
      const TimeNs next = poll_busy(now, busy);
      if (busy || next != now) return next;
      // Pipelined: start the next measurement, then read the previous result, which stays valid meanwhile.
      const bool bias = config_.bias_correction_interval > 0 &&
                        measurements_ % static_cast<std::uint64_t>(config_.bias_correction_interval) == 0;
      if (auto w = write(kAcqCommand, bias ? kMeasureBiasCorrected : kMeasure); !w)
        return fail(now, w.error());
      ++measurements_;
      if (have_previous_) {
        std::uint8_t sig = 0, d[2] = {};
        if (auto r = read(kSignalStrength, &sig, 1); !r) return fail(now, r.error());
        if (auto r = read(kFullDelayHigh, d, 2); !r) return fail(now, r.error());
        const double range = static_cast<double>((d[0] << 8) | d[1]) / 100.0;
        snap_.stamp_ns = now;
        snap_.signal = sig;
        snap_.valid = sig >= kMinSignal && range > 0.0 && range <= kMaxRangeM;
        snap_.range_m = range;
        ++snap_.readings;
        if (!snap_.valid) ++snap_.invalid;
        snap_.health = Health::kOk;
        failures_in_row_ = 0;
        snapshot_.store(snap_);
      }
      have_previous_ = true;
      return now + period_ns_;
    }
  }
  return now + period_ns_;
}

}  // namespace followd::lidarlite
