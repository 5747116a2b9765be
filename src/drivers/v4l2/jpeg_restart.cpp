// SPDX-License-Identifier: Apache-2.0
// A window of a JPEG cut out of its restart intervals (ITU-T T.81 B.2.4.4, E.1.4 and F.1.2.1.3: each interval
// starts with zero DC predictions and ends byte-aligned before its RSTn marker).
#include "drivers/v4l2/jpeg_restart.hpp"

#include <algorithm>
#include <cstring>

namespace followd::v4l2 {
namespace {

int be16(const std::uint8_t* p) {
  return (p[0] << 8) | p[1];
}

void put_be16(std::uint8_t* p, int v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v & 0xff);
}

int div_up(int a, int b) {
  return (a + b - 1) / b;
}

}  // namespace

void JpegRestartIndex::reset(const std::uint8_t* data, std::size_t size, int width, int height) {
  data_ = data, size_ = size;
  width_ = width, height_ = height;
  parsed_ = usable_ = false;
  sof_ = scan_ = 0;
  interval_ = 0;
  ends_.clear();
  scanned_ = 0;
}

bool JpegRestartIndex::parse() {
  parsed_ = true;
  if (size_ < 4 || data_[0] != 0xFF || data_[1] != 0xD8) return false;
  std::size_t i = 2;
  int components = 0, hmax = 1, vmax = 1;
  while (i + 4 <= size_) {
    if (data_[i] != 0xFF) return false;
    const std::uint8_t marker = data_[i + 1];
    if (marker == 0xFF) {  // a fill byte before a marker
      ++i;
      continue;
    }
    const auto length = static_cast<std::size_t>(be16(data_ + i + 2));
    if (length < 2 || i + 2 + length > size_) return false;
    const std::uint8_t* s = data_ + i + 4;
    const std::size_t n = length - 2;
    if (marker == 0xC0 || marker == 0xC1) {  // baseline or extended sequential, Huffman-coded
      if (n < 6 || s[0] != 8) return false;
      components = s[5];
      if (be16(s + 1) != height_ || be16(s + 3) != width_ || height_ == 0 || width_ == 0 || components < 1 ||
          n < 6 + 3 * static_cast<std::size_t>(components))
        return false;
      for (int c = 0; c < components; ++c) {
        const int h = s[7 + 3 * c] >> 4, v = s[7 + 3 * c] & 0x0f;
        if (h == 0 || v == 0) return false;
        hmax = std::max(hmax, h), vmax = std::max(vmax, v);
      }
      sof_ = i + 5;
    } else if (marker >= 0xC2 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      return false;  // progressive, lossless or arithmetic-coded: not cut
    } else if (marker == 0xDD) {
      if (n < 2) return false;
      interval_ = be16(s);
    } else if (marker == 0xDA) {
      // One scan of every component (interleaved when there are several): the only scan of the image.
      if (sof_ == 0 || n < 1 || s[0] != components) return false;
      scan_ = i + 2 + length;
      break;
    }
    i += 2 + length;
  }
  if (scan_ == 0 || interval_ == 0) return false;
  // A single component is coded block by block; several, in MCUs of the largest sampling factors.
  mcu_w_ = components == 1 ? 8 : 8 * hmax;
  mcu_h_ = components == 1 ? 8 : 8 * vmax;
  mcus_per_row_ = div_up(width_, mcu_w_);
  if (mcus_per_row_ % interval_ != 0 && interval_ % mcus_per_row_ != 0) return false;
  intervals_ = static_cast<std::size_t>(div_up(mcus_per_row_ * div_up(height_, mcu_h_), interval_));
  usable_ = true;
  return true;
}

int JpegRestartIndex::interval_mcus() {
  if (!parsed_) (void)parse();
  return interval_;
}

bool JpegRestartIndex::cuttable() {
  if (!parsed_) (void)parse();
  return usable_;
}

bool JpegRestartIndex::find_intervals(std::size_t upto) {
  if (ends_.empty()) scanned_ = scan_;
  while (ends_.size() <= upto) {
    const void* hit = scanned_ < size_ ? std::memchr(data_ + scanned_, 0xFF, size_ - scanned_) : nullptr;
    if (hit == nullptr) return false;
    const auto at = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - data_);
    if (at + 1 >= size_) return false;
    const std::uint8_t next = data_[at + 1];
    if (next == 0x00) {  // a stuffed 0xFF data byte
      scanned_ = at + 2;
      continue;
    }
    if (next == 0xFF) {  // a fill byte before a marker
      scanned_ = at + 1;
      continue;
    }
    const std::size_t k = ends_.size();
    if (next >= 0xD0 && next <= 0xD7) {
      // RSTn ends interval k; it must be numbered k mod 8 and there must be an interval after it.
      if (static_cast<std::size_t>(next - 0xD0) != k % 8 || k + 1 >= intervals_) return false;
      ends_.push_back(at);
      scanned_ = at + 2;
      continue;
    }
    if (k + 1 != intervals_) return false;  // any other marker ends the scan, after the last interval only
    ends_.push_back(at);
    scanned_ = at;
  }
  return true;
}

bool JpegRestartIndex::cut(const cv::Rect& window, std::vector<std::uint8_t>& out, cv::Rect& placed) {
  if (!parsed_) (void)parse();
  if (!usable_) return false;
  const cv::Rect area = window & cv::Rect(0, 0, width_, height_);
  if (area.area() <= 0) return false;
  const int c0 = area.x / mcu_w_, c1 = (area.x + area.width - 1) / mcu_w_ + 1;   // MCU columns
  const int r0 = area.y / mcu_h_, r1 = (area.y + area.height - 1) / mcu_h_ + 1;  // MCU rows
  // The intervals to copy: rows [row0, row1) of intervals, columns [col0, col1) of each row's intervals.
  int per_row = 1, row0 = 0, row1 = 0, col0 = 0, col1 = 1, x0 = 0, x1 = width_, y0 = 0, y1 = 0;
  if (interval_ <= mcus_per_row_) {  // intervals divide a row of MCUs: cut columns too
    per_row = mcus_per_row_ / interval_;
    row0 = r0, row1 = r1;
    col0 = c0 / interval_, col1 = (c1 - 1) / interval_ + 1;
    x0 = col0 * interval_ * mcu_w_, x1 = std::min(width_, col1 * interval_ * mcu_w_);
    y0 = r0 * mcu_h_, y1 = std::min(height_, r1 * mcu_h_);
  } else {  // each interval is whole rows of MCUs
    const int rows = interval_ / mcus_per_row_;
    row0 = r0 / rows, row1 = (r1 - 1) / rows + 1;
    y0 = row0 * rows * mcu_h_, y1 = std::min(height_, row1 * rows * mcu_h_);
  }
  const auto last = static_cast<std::size_t>((row1 - 1) * per_row + col1 - 1);
  if (!find_intervals(last)) {
    usable_ = false;  // corrupt or not what the header says: the frame is decoded as it is
    return false;
  }
  placed = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  out.assign(data_, data_ + scan_);  // the headers: tables, restart interval, frame and scan
  put_be16(out.data() + sof_, placed.height);
  put_be16(out.data() + sof_ + 2, placed.width);
  std::size_t copied = 0;
  for (int row = row0; row < row1; ++row) {
    for (int col = col0; col < col1; ++col) {
      const auto k = static_cast<std::size_t>(row * per_row + col);
      if (copied > 0) {
        out.push_back(0xFF);
        out.push_back(static_cast<std::uint8_t>(0xD0 + (copied - 1) % 8));
      }
      out.insert(out.end(), data_ + (k == 0 ? scan_ : ends_[k - 1] + 2), data_ + ends_[k]);
      ++copied;
    }
  }
  out.push_back(0xFF);
  out.push_back(0xD9);
  return true;
}

}  // namespace followd::v4l2
