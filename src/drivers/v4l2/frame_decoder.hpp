// SPDX-License-Identifier: Apache-2.0
// Frames decoded on demand to 8-bit grey: all of a frame, a window of it, or nothing. A camera's frame
// processing asks for what it looks at: an idle frame is never decoded, a tracked frame decodes the window
// around the target (for MJPEG through libjpeg-turbo's crop and skip API, widened to the JPEG's MCU grid;
// when the JPEG has restart markers, only the restart intervals that cover the window are decoded), and the
// whole frame only when the window holds nothing. Thread-bound (the camera's thread).
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "drivers/v4l2/jpeg_restart.hpp"

namespace followd::v4l2 {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  /// The whole frame as grey, decoded at most once per frame; nullptr when the frame is corrupt.
  virtual const cv::Mat* all() = 0;
  /// A frame-sized grey image in which at least `window` (clipped to the frame) holds this frame's pixels;
  /// `decoded` is the part that does (the rest is undefined). nullptr when the frame is corrupt.
  virtual const cv::Mat* window(const cv::Rect& window, cv::Rect& decoded) = 0;
  /// What was decoded of this frame so far, in pixels (for the camera's statistics).
  virtual std::uint64_t decoded_px() const = 0;
  /// The frame's JPEG bytes as the camera sent them (an MJPEG frame); false for any other frame.
  virtual bool jpeg(const std::uint8_t*& data, std::size_t& size) const {
    (void)data, (void)size;
    return false;
  }
};

/// A frame that is grey already (a rendered frame in lockstep, a test image).
class GrayFrame final : public FrameSource {
 public:
  explicit GrayFrame(const cv::Mat& gray) : gray_(gray) {}
  int width() const override { return gray_.cols; }
  int height() const override { return gray_.rows; }
  const cv::Mat* all() override;
  const cv::Mat* window(const cv::Rect& window, cv::Rect& decoded) override;
  std::uint64_t decoded_px() const override { return 0; }

 private:
  const cv::Mat& gray_;
};

/// A frame as the camera sent it: MJPEG, YUYV or GREY bytes (V4L2 fourccs).
class EncodedFrame final : public FrameSource {
 public:
  /// Takes the frame's bytes (they stay the caller's and must stay valid until the next reset). False when
  /// the container is broken: a JPEG without its start or end marker (a frame cut short), a raw frame shorter
  /// than its size. A JPEG whose data is corrupt inside is refused when it is decoded.
  bool reset(std::uint32_t fourcc, int width, int height, std::uint32_t bytesperline,
             const std::uint8_t* data, std::size_t size);
  int width() const override { return width_; }
  int height() const override { return height_; }
  const cv::Mat* all() override;
  const cv::Mat* window(const cv::Rect& window, cv::Rect& decoded) override;
  std::uint64_t decoded_px() const override { return decoded_px_; }
  bool jpeg(const std::uint8_t*& data, std::size_t& size) const override;
  std::uint32_t fourcc() const { return fourcc_; }
  std::size_t size() const { return size_; }
  /// An MJPEG frame's restart markers: their interval and whether windows are cut from them.
  JpegRestartIndex& restart() { return restart_; }
  /// Windows decoded from their restart intervals alone since this frame's reset (0 or 1).
  std::uint64_t cut_decodes() const { return cut_decodes_; }

 private:
  bool decode(const cv::Rect& area, cv::Rect& decoded);
  bool decode_jpeg(const cv::Rect& area, cv::Rect& decoded);
  std::uint32_t fourcc_ = 0;
  int width_ = 0, height_ = 0;
  std::size_t stride_ = 0;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  JpegRestartIndex restart_;
  std::vector<std::uint8_t> cut_;  // the window's restart intervals as a JPEG of their own
  std::uint64_t cut_decodes_ = 0;
  cv::Mat gray_;
  cv::Rect have_;  // the part of gray_ that holds this frame
  bool failed_ = false;
  std::uint64_t decoded_px_ = 0;
};

}  // namespace followd::v4l2
