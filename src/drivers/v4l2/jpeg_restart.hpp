// SPDX-License-Identifier: Apache-2.0
// A window of a JPEG cut out of its bytes, for JPEGs whose scan has restart markers (a DRI segment and RSTn
// markers, which many UVC cameras send). Each restart interval is coded on its own (the DC predictors start
// again at zero), so the intervals that cover a window can be copied into a smaller JPEG of their own, with
// the same tables, and decoded without entropy-decoding the rest of the frame. libjpeg-turbo's crop and skip
// API still decodes every row above the window and the full width of every row in it; with restart
// intervals of a few MCUs the cost follows the window's area instead.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace followd::v4l2 {

/// Where the restart intervals of one JPEG frame are: parsed once per frame, on first use.
class JpegRestartIndex {
 public:
  /// Forgets the last frame; `data` stays the caller's until the next reset. A JPEG whose own size is not
  /// `width` x `height` (what the camera said it sends) is never cut.
  void reset(const std::uint8_t* data, std::size_t size, int width, int height);
  /// Writes into `out` a JPEG holding the restart intervals that cover `area` (clipped to the frame) and
  /// sets `placed` to where that JPEG's pixels lie in the frame. False when the frame cannot be cut this way:
  /// no restart markers, intervals that do not line up with the MCU rows (an interval must divide a row of
  /// MCUs or be whole rows of them), a progressive or multi-scan JPEG, or markers that are not where the
  /// interval count puts them (corrupt data: decoding the frame as it is will refuse it).
  bool cut(const cv::Rect& area, std::vector<std::uint8_t>& out, cv::Rect& placed);
  /// The frame's restart interval in MCUs (0: no restart markers) and whether windows can be cut from it.
  int interval_mcus();
  bool cuttable();

 private:
  bool parse();
  bool find_intervals(std::size_t upto);
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  bool parsed_ = false, usable_ = false;
  std::size_t sof_ = 0;         // offset of the frame header's height field
  std::size_t scan_ = 0;        // first byte of the entropy-coded data
  int width_ = 0, height_ = 0;  // the camera's: the JPEG's own must match
  int mcu_w_ = 0, mcu_h_ = 0, mcus_per_row_ = 0, interval_ = 0;
  std::size_t intervals_ = 0;
  // ends_[k]: the byte after interval k's data (its RSTn marker or the EOI). Interval k starts at the scan's
  // first byte (k = 0) or after the marker that ends interval k - 1.
  std::vector<std::size_t> ends_;
  std::size_t scanned_ = 0;  // where the marker search goes on
};

}  // namespace followd::v4l2
