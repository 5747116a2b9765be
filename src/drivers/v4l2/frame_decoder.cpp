// SPDX-License-Identifier: Apache-2.0
// Frames decoded on demand.
#include "drivers/v4l2/frame_decoder.hpp"

#include <linux/videodev2.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

// jpeglib.h needs FILE and size_t declared first.
#include <jpeglib.h>

namespace followd::v4l2 {

const cv::Mat* GrayFrame::all() {
  return gray_.empty() ? nullptr : &gray_;
}

const cv::Mat* GrayFrame::window(const cv::Rect& window, cv::Rect& decoded) {
  decoded = window & cv::Rect(0, 0, gray_.cols, gray_.rows);
  return all();
}

bool EncodedFrame::reset(std::uint32_t fourcc, int width, int height, std::uint32_t bytesperline,
                         const std::uint8_t* data, std::size_t size) {
  fourcc_ = fourcc, width_ = width, height_ = height, data_ = data, size_ = size;
  have_ = {};
  failed_ = false;
  decoded_px_ = 0;
  cut_decodes_ = 0;
  restart_.reset(data, size, width, height);
  if (gray_.rows != height || gray_.cols != width) gray_.create(height, width, CV_8UC1);
  const auto w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
      stride_ = bytesperline ? bytesperline : w;
      failed_ = h == 0 || size < stride_ * (h - 1) + w;
      break;
    case V4L2_PIX_FMT_YUYV:
      stride_ = bytesperline ? bytesperline : 2 * w;
      failed_ = size < stride_ * h;
      break;
    default:
      // A UVC frame cut short has no end-of-image marker; libjpeg would still "decode" it into garbage.
      while (size_ > 2 && data_[size_ - 1] == 0) --size_;
      failed_ = size_ < 4 || data_[0] != 0xFF || data_[1] != 0xD8 || data_[size_ - 2] != 0xFF ||
                data_[size_ - 1] != 0xD9;
      break;
  }
  return !failed_;
}

bool EncodedFrame::jpeg(const std::uint8_t*& data, std::size_t& size) const {
  if (fourcc_ != V4L2_PIX_FMT_MJPEG || data_ == nullptr || failed_) return false;
  data = data_;
  size = size_;
  return true;
}

const cv::Mat* EncodedFrame::all() {
  cv::Rect decoded;
  return window(cv::Rect(0, 0, width_, height_), decoded);
}

const cv::Mat* EncodedFrame::window(const cv::Rect& window, cv::Rect& decoded) {
  if (failed_) return nullptr;
  const cv::Rect area = window & cv::Rect(0, 0, width_, height_);
  if (area.area() <= 0 || (area & have_) == area) {  // nothing asked, or decoded already
    decoded = area.area() <= 0 ? cv::Rect() : have_;
    return &gray_;
  }
  if (!decode(area, decoded)) {
    failed_ = true;
    return nullptr;
  }
  have_ = decoded;
  decoded_px_ += static_cast<std::uint64_t>(decoded.area());
  return &gray_;
}

bool EncodedFrame::decode(const cv::Rect& area, cv::Rect& decoded) {
  switch (fourcc_) {
    case V4L2_PIX_FMT_GREY:
      for (int y = area.y; y < area.y + area.height; ++y) {
        std::memcpy(gray_.ptr(y) + area.x,
                    data_ + stride_ * static_cast<std::size_t>(y) + static_cast<std::size_t>(area.x),
                    static_cast<std::size_t>(area.width));
      }
      decoded = area;
      return true;
    case V4L2_PIX_FMT_YUYV:
      for (int y = area.y; y < area.y + area.height; ++y) {  // the Y plane: every other byte
        const std::uint8_t* src = data_ + stride_ * static_cast<std::size_t>(y);
        std::uint8_t* dst = gray_.ptr(y);
        for (int x = area.x; x < area.x + area.width; ++x) dst[x] = src[2 * x];
      }
      decoded = area;
      return true;
    default:
      return decode_jpeg(area, decoded);
  }
}

namespace {

// libjpeg reports errors through a callback that must not return: it jumps back into decode_jpeg. Warnings
// (corrupt data that libjpeg would decode into garbage) count as errors too: a frame is used whole or not at
// all.
struct JpegErrors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};

[[noreturn]] void jpeg_fail(j_common_ptr cinfo) {
  std::longjmp(reinterpret_cast<JpegErrors*>(cinfo->err)->jump, 1);
}

void jpeg_message(j_common_ptr cinfo, int level) {
  if (level < 0) jpeg_fail(cinfo);  // a warning: corrupt data
}

void jpeg_silent(j_common_ptr) {}

// Only plain C objects live across the setjmp: the jump skips no destructor.
bool decode_jpeg_rows(const std::uint8_t* data, std::size_t size, int width, int height, int x0, int y0,
                      int x1, int y1, std::uint8_t* pixels, std::size_t step, int* out_x0, int* out_x1) {
  jpeg_decompress_struct cinfo;
  JpegErrors errors;
  cinfo.err = jpeg_std_error(&errors.mgr);
  errors.mgr.error_exit = jpeg_fail;
  errors.mgr.emit_message = jpeg_message;
  errors.mgr.output_message = jpeg_silent;
  jpeg_create_decompress(&cinfo);
  if (setjmp(errors.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK ||
      cinfo.image_width != static_cast<JDIMENSION>(width) ||
      cinfo.image_height != static_cast<JDIMENSION>(height)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  cinfo.out_color_space = JCS_GRAYSCALE;  // the luma only: the chroma is never transformed
  jpeg_start_decompress(&cinfo);
  JDIMENSION xoffset = static_cast<JDIMENSION>(x0), cols = static_cast<JDIMENSION>(x1 - x0);
  if (cols < cinfo.output_width) jpeg_crop_scanline(&cinfo, &xoffset, &cols);  // widened to the MCU grid
  if (y0 > 0) jpeg_skip_scanlines(&cinfo, static_cast<JDIMENSION>(y0));
  while (cinfo.output_scanline < static_cast<JDIMENSION>(y1)) {
    JSAMPROW row = pixels + step * cinfo.output_scanline + xoffset;
    if (jpeg_read_scanlines(&cinfo, &row, 1) != 1) {
      jpeg_destroy_decompress(&cinfo);
      return false;
    }
  }
  if (cinfo.output_scanline == cinfo.output_height) {
    jpeg_finish_decompress(&cinfo);
  } else {
    jpeg_abort_decompress(&cinfo);  // the rows below the window are not needed
  }
  jpeg_destroy_decompress(&cinfo);
  *out_x0 = static_cast<int>(xoffset);
  *out_x1 = static_cast<int>(xoffset + cols);
  return true;
}

}  // namespace

bool EncodedFrame::decode_jpeg(const cv::Rect& area, cv::Rect& decoded) {
  int x0 = 0, x1 = 0;
  // A window of a frame with restart markers: only the intervals that cover it. Should that JPEG not decode,
  // the frame itself is decoded below and decides whether the frame is corrupt.
  cv::Rect placed;
  if (area != cv::Rect(0, 0, width_, height_) && restart_.cut(area, cut_, placed) &&
      decode_jpeg_rows(cut_.data(), cut_.size(), placed.width, placed.height, area.x - placed.x,
                       area.y - placed.y, area.x + area.width - placed.x, area.y + area.height - placed.y,
                       gray_.ptr(placed.y) + placed.x, gray_.step, &x0, &x1)) {
    ++cut_decodes_;
    decoded = cv::Rect(placed.x + x0, area.y, x1 - x0, area.height);
    return true;
  }
  if (!decode_jpeg_rows(data_, size_, width_, height_, area.x, area.y, area.x + area.width,
                        area.y + area.height, gray_.data, gray_.step, &x0, &x1)) {
    return false;
  }
  decoded = cv::Rect(x0, area.y, x1 - x0, area.height);
  return true;
}

}  // namespace followd::v4l2
