// SPDX-License-Identifier: Apache-2.0
// A track's beacon code.
#include "tracking/blink_decoder.hpp"

#include <cmath>

namespace followd::tracking {
namespace {
constexpr TimeNs kHorizonNs = 6 * kNsPerSecond;  // pulses older than this no longer speak for the track
constexpr double kMaxLitGapOfDark = 0.8;  // lit observations closer than this part of the pulse miss none
}  // namespace

const char* beacon_code_name(BeaconCode c) {
  switch (c) {
    case BeaconCode::kUnknown:
      return "unknown";
    case BeaconCode::kPerson:
      return "person";
    case BeaconCode::kOther:
      return "other";
  }
  return "?";
}

void BlinkDecoder::close_run(const BlinkParams& p) {
  in_dark_ = false;
  // A pulse: no longer than the code's, its end seen closely. A longer dark run is the apex hidden (a
  // hand, someone's shoulder), and a run whose end went unseen may have been one.
  const double length_s = ns_to_s(last_dark_ns_ - dark_start_ns_);
  if (length_s > p.dark_s + p.tolerance_s) return;
  if (count_ == kOnsets) {
    head_ = (head_ + 1) % kOnsets;
    --count_;
  }
  onsets_[(head_ + count_) % kOnsets] = dark_start_ns_;
  ++count_;
  // A pulse from a beacon judged steady (or off its phase while lit): the track now holds a coded beacon
  // (two people's tracks met, and it took the other's). What it showed before no longer speaks for it.
  if (lit_verdict_) {
    code_ = BeaconCode::kUnknown;
    lit_verdict_ = false;
    head_ = (head_ + count_ - 1) % kOnsets;
    count_ = 1;
  }
}

void BlinkDecoder::observe(TimeNs stamp_ns, bool dark, const BlinkParams& p) {
  if (last_ns_ != 0 && stamp_ns <= last_ns_) return;  // another camera's older frame
  const double gap_s = last_ns_ == 0 ? 1e9 : ns_to_s(stamp_ns - last_ns_);
  if (dark) {
    if (in_dark_ && gap_s > p.dark_s) in_dark_ = false;  // the run before ended unseen: not a pulse
    if (!in_dark_) {
      in_dark_ = true;
      dark_start_ns_ = stamp_ns;
    }
    last_dark_ns_ = stamp_ns;
    lit_run_start_ns_ = 0;
  } else {
    if (in_dark_) {
      if (gap_s <= p.dark_s) {
        close_run(p);
      } else {
        in_dark_ = false;
      }
    }
    if (lit_run_start_ns_ == 0 || gap_s > kMaxLitGapOfDark * p.dark_s) lit_run_start_ns_ = stamp_ns;
  }
  last_ns_ = stamp_ns;
  decide(stamp_ns, p);
}

void BlinkDecoder::decide(TimeNs now_ns, const BlinkParams& p) {
  while (count_ > 0 && now_ns - onsets_[head_] > kHorizonNs) {
    head_ = (head_ + 1) % kOnsets;
    --count_;
  }
  if (p.period_s <= 0) return;  // (the person's beacon carries no code: nothing to read)
  // Lit all along, observed closely, for longer than a period and its pulse: no code, or not this one.
  if (lit_run_start_ns_ != 0 && ns_to_s(now_ns - lit_run_start_ns_) > p.period_s + p.dark_s + p.tolerance_s) {
    code_ = BeaconCode::kOther;
    lit_verdict_ = true;
    return;
  }
  // The person's code read, its phase known: lit all through the pulse it was due to show is someone else's
  // beacon (their tracks met, and this one took over another's), sooner than a whole period.
  if (code_ == BeaconCode::kPerson && count_ > 0 && lit_run_start_ns_ != 0) {
    const double last_s = ns_to_s(onsets_[(head_ + count_ - 1) % kOnsets]);
    const double run_s = ns_to_s(lit_run_start_ns_), now_s = ns_to_s(now_ns);
    const double k = std::ceil((run_s + p.tolerance_s - last_s) / p.period_s);
    const double due_s = last_s + std::max(1.0, k) * p.period_s;
    if (due_s - p.tolerance_s >= run_s && now_s > due_s + p.dark_s) {
      code_ = BeaconCode::kOther;
      lit_verdict_ = true;
      return;
    }
  }
  auto fits = [&](TimeNs a, TimeNs b) {
    const double d = std::abs(ns_to_s(b - a));
    const double k = std::round(d / p.period_s);
    return k >= 1 && std::abs(d - k * p.period_s) <= p.tolerance_s;
  };
  // Two pulses one period apart, lit between them: the person's code, read within two periods of first
  // seeing the beacon (a third pulse can still undo it, below: a stray dark frame and a pulse that fit by
  // chance are outvoted).
  if (count_ == 2 && code_ == BeaconCode::kUnknown) {
    const double d = ns_to_s(onsets_[(head_ + 1) % kOnsets] - onsets_[head_]);
    if (std::abs(d - p.period_s) <= p.tolerance_s) code_ = BeaconCode::kPerson;
    return;
  }
  if (count_ < 3) return;
  // The onset that the most others fall in phase with: the code's phase, a stray dark frame left out.
  std::size_t best = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    std::size_t score = 0;
    for (std::size_t j = 0; j < count_; ++j) {
      if (j != i && fits(onsets_[(head_ + i) % kOnsets], onsets_[(head_ + j) % kOnsets])) ++score;
    }
    best = std::max(best, score);
  }
  const std::size_t others = count_ - 1;
  if (best >= 2 && 10 * best >= 6 * others) {
    code_ = BeaconCode::kPerson;
    lit_verdict_ = false;
  } else if (2 * best < others) {
    code_ = BeaconCode::kOther;
    lit_verdict_ = false;
  }
}

}  // namespace followd::tracking
