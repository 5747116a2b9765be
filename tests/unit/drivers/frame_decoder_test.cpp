// SPDX-License-Identifier: Apache-2.0
// Frames decoded on demand: a window of an MJPEG frame decodes to the same pixels as the whole frame, widened
// to the JPEG's MCU grid and no further; the whole frame is decoded once; corrupt data inside a JPEG is
// refused whether the whole frame or a window is asked for; GREY and YUYV windows copy only the window.
#include "drivers/v4l2/frame_decoder.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace followd::v4l2 {
namespace {

cv::Mat textured(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x * 7 + y * 13 + (x * y) % 31) & 0xff);
  return m;
}

std::vector<std::uint8_t> jpeg(const cv::Mat& image, bool colour) {
  cv::Mat in = image;
  if (colour) cv::cvtColor(image, in, cv::COLOR_GRAY2BGR);  // three components, 4:2:0: a 16x16 MCU
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".jpg", in, out, {cv::IMWRITE_JPEG_QUALITY, 85}));
  return out;
}

TEST(FrameDecoder, AJpegWindowMatchesTheWholeFrameOnItsMcuGrid) {
  const cv::Mat image = textured(640, 480);
  for (const bool colour : {false, true}) {
    const std::vector<std::uint8_t> bytes = jpeg(image, colour);
    EncodedFrame whole, part;
    ASSERT_TRUE(whole.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bytes.data(), bytes.size()));
    ASSERT_TRUE(part.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bytes.data(), bytes.size()));
    const cv::Mat* all = whole.all();
    ASSERT_NE(all, nullptr);
    const cv::Mat reference = all->clone();
    EXPECT_EQ(whole.decoded_px(), 640u * 480u);
    const cv::Rect want(203, 157, 90, 70);
    cv::Rect got;
    const cv::Mat* win = part.window(want, got);
    ASSERT_NE(win, nullptr);
    EXPECT_EQ(got & want, want) << "the decoded part holds the window";
    const int mcu = colour ? 16 : 8;
    EXPECT_EQ(got.x % mcu, 0) << "widened to the MCU grid";
    EXPECT_LT(want.x - got.x, mcu);
    EXPECT_LT(got.x + got.width - (want.x + want.width), 2 * mcu);
    EXPECT_EQ(got.y, want.y);
    EXPECT_EQ(got.height, want.height);
    EXPECT_LT(part.decoded_px(), 640u * 480u / 10) << "only the window";
    EXPECT_EQ(cv::norm((*win)(got), reference(got), cv::NORM_INF), 0) << "colour " << colour;
    // The whole frame after a window: decoded now, once.
    ASSERT_NE(part.all(), nullptr);
    const std::uint64_t after = part.decoded_px();
    ASSERT_NE(part.all(), nullptr);
    EXPECT_EQ(part.decoded_px(), after);
    EXPECT_EQ(cv::norm(*part.all(), reference, cv::NORM_INF), 0);
  }
}

TEST(FrameDecoder, CorruptJpegDataIsRefusedWholeAndWindowed) {
  const std::vector<std::uint8_t> good = jpeg(textured(640, 480), false);
  // Cut short: no end-of-image marker, refused at once.
  EncodedFrame f;
  EXPECT_FALSE(f.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, good.data(), good.size() / 2));
  EXPECT_EQ(f.all(), nullptr);
  // Garbage inside the entropy-coded data, the markers intact: refused when decoded.
  std::vector<std::uint8_t> bad = good;
  for (std::size_t i = bad.size() / 3; i < bad.size() / 3 + 400; ++i) bad[i] = 0xFF;
  ASSERT_TRUE(f.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bad.data(), bad.size()));
  EXPECT_EQ(f.all(), nullptr);
  ASSERT_TRUE(f.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bad.data(), bad.size()));
  cv::Rect got;
  EXPECT_EQ(f.window({0, 400, 640, 80}, got), nullptr) << "the rows below the garbage";
  // The wrong size is refused too.
  ASSERT_TRUE(f.reset(V4L2_PIX_FMT_MJPEG, 320, 240, 0, good.data(), good.size()));
  EXPECT_EQ(f.all(), nullptr);
  // A good frame after the bad ones decodes.
  ASSERT_TRUE(f.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, good.data(), good.size()));
  EXPECT_NE(f.all(), nullptr);
}

TEST(FrameDecoder, RawWindowsCopyOnlyTheWindow) {
  const cv::Mat image = textured(64, 48);
  std::vector<std::uint8_t> yuyv(64 * 48 * 2);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      yuyv[static_cast<std::size_t>(y * 128 + 2 * x)] = image.at<std::uint8_t>(y, x);
      yuyv[static_cast<std::size_t>(y * 128 + 2 * x + 1)] = 128;
    }
  const std::vector<std::uint8_t> grey(image.datastart, image.dataend);
  using Raw = std::pair<std::uint32_t, const std::vector<std::uint8_t>*>;
  for (const auto& [fourcc, bytes] : {Raw{V4L2_PIX_FMT_YUYV, &yuyv}, Raw{V4L2_PIX_FMT_GREY, &grey}}) {
    EncodedFrame f;
    ASSERT_TRUE(f.reset(fourcc, 64, 48, 0, bytes->data(), bytes->size()));
    cv::Rect got;
    const cv::Mat* win = f.window({10, 12, 20, 8}, got);
    ASSERT_NE(win, nullptr);
    EXPECT_EQ(got, cv::Rect(10, 12, 20, 8));
    EXPECT_EQ(f.decoded_px(), 160u);
    EXPECT_EQ(cv::norm((*win)(got), image(got), cv::NORM_INF), 0);
    EXPECT_FALSE(f.reset(fourcc, 64, 48, 0, bytes->data(), bytes->size() - 200)) << "a short frame";
  }
}

}  // namespace
}  // namespace followd::v4l2
