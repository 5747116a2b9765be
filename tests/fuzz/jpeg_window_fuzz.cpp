// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes as a 64x48 MJPEG frame, a window of it decoded (from its restart
// intervals when it has them) and then the whole frame. Nothing may read or write outside the bytes or the
// frame, and a window cut from restart intervals must hold the whole frame's pixels whenever both decode.
#include <linux/videodev2.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "drivers/v4l2/frame_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using followd::v4l2::EncodedFrame;
  constexpr int kW = 64, kH = 48;
  if (size < 4) return 0;
  // The first four bytes pick the window; the rest is the frame.
  const cv::Rect want(data[0] % kW, data[1] % kH, 1 + data[2] % kW, 1 + data[3] % kH);
  EncodedFrame frame;
  if (!frame.reset(V4L2_PIX_FMT_MJPEG, kW, kH, 0, data + 4, size - 4)) return 0;
  cv::Rect got;
  const cv::Mat* window = frame.window(want, got);
  if (window == nullptr) return 0;
  const cv::Rect in_frame = want & cv::Rect(0, 0, kW, kH);
  if ((got & in_frame) != in_frame) std::abort();
  const cv::Mat part = (*window)(got).clone();
  const bool cut = frame.cut_decodes() > 0;
  EncodedFrame again;
  (void)again.reset(V4L2_PIX_FMT_MJPEG, kW, kH, 0, data + 4, size - 4);
  const cv::Mat* whole = again.all();
  if (cut && whole != nullptr && cv::norm(part, (*whole)(got), cv::NORM_INF) != 0) std::abort();
  return 0;
}
