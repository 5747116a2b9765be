// SPDX-License-Identifier: Apache-2.0
// One track's beacon code, read over frames: a coded beacon's apex LED goes dark for a short pulse once
// every period. The decoder is fed each of the track's observations in capture order (the apex lit or dark)
// and keeps the onsets of the last few dark pulses (a dark run no longer than the pulse; a longer one is
// the apex hidden, not a code). The code is the person's when the first two pulses come one period apart,
// or when the onsets fall on one phase of the person's period (within the tolerance, a missed pulse
// allowed); someone else's when they do not, or when the beacon
// stays lit, observed closely enough that a pulse could not have been missed, for longer than a period. Only
// a coded person's beacon (period > 0) is read. Trivially copyable; no allocation.
#pragma once

#include <array>
#include <cstdint>

#include "core/time.hpp"

namespace followd::tracking {

enum class BeaconCode : std::uint8_t {
  kUnknown = 0,  // not read yet
  kPerson = 1,   // the person's code
  kOther = 2,    // another code, or none where the person's beacon has one
};
const char* beacon_code_name(BeaconCode c);

struct BlinkParams {
  double period_s = 0;  // the person's code; 0: their beacon is steady
  double dark_s = 0.1;
  double tolerance_s = 0.07;
};

class BlinkDecoder {
 public:
  static constexpr std::size_t kOnsets = 6;
  void reset() { *this = BlinkDecoder{}; }
  void observe(TimeNs stamp_ns, bool dark, const BlinkParams& p);
  BeaconCode code() const { return code_; }
  std::size_t onsets() const { return count_; }
  /// The newest pulse's onset; 0 when none is kept.
  TimeNs last_onset_ns() const { return onset_ns(0); }
  /// The `back`-th newest onset (0: the newest); 0 when there are not that many.
  TimeNs onset_ns(std::size_t back) const {
    return back < count_ ? onsets_[(head_ + count_ - 1 - back) % kOnsets] : 0;
  }

 private:
  void close_run(const BlinkParams& p);
  void decide(TimeNs now_ns, const BlinkParams& p);
  std::array<TimeNs, kOnsets> onsets_{};  // a ring, oldest first from head_
  std::size_t head_ = 0, count_ = 0;
  bool in_dark_ = false;
  TimeNs dark_start_ns_ = 0, last_dark_ns_ = 0, last_ns_ = 0;
  TimeNs lit_run_start_ns_ = 0;  // the start of an unbroken run of lit observations (0: none)
  BeaconCode code_ = BeaconCode::kUnknown;
  bool lit_verdict_ = false;  // code_ came of the beacon staying lit, not of its pulses
};

}  // namespace followd::tracking
