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

std::vector<std::uint8_t> jpeg(const cv::Mat& image, bool colour, int restart_mcus = 0) {
  cv::Mat in = image;
  if (colour) cv::cvtColor(image, in, cv::COLOR_GRAY2BGR);  // three components, 4:2:0: a 16x16 MCU
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".jpg", in, out,
                           {cv::IMWRITE_JPEG_QUALITY, 85, cv::IMWRITE_JPEG_RST_INTERVAL, restart_mcus}));
  return out;
}

// Where the n-th RSTn marker of a JPEG is (the offset of its 0xFF), or the size when it has fewer.
std::size_t restart_marker(const std::vector<std::uint8_t>& bytes, int n) {
  for (std::size_t i = 0; i + 1 < bytes.size(); ++i) {
    if (bytes[i] == 0xFF && bytes[i + 1] >= 0xD0 && bytes[i + 1] <= 0xD7 && n-- == 0) return i;
  }
  return bytes.size();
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

// Restart intervals of one MCU, a few, a row and two rows, for grey (8x8 MCUs) and colour (16x16), on a frame
// whose right and bottom MCUs are partial: every window decodes from its intervals alone to the same pixels
// as the whole frame. An interval that does not line up with the rows is decoded the usual way.
TEST(FrameDecoder, AJpegWithRestartMarkersDecodesAWindowFromItsIntervalsAlone) {
  const int w = 636, h = 476;  // 80 grey MCUs a row (40 colour), the last one partial; 60 rows (30)
  const cv::Mat image = textured(w, h);
  struct Case {
    bool colour;
    int interval;
    bool cut;
  };
  for (const Case c :
       {Case{false, 1, true}, Case{false, 4, true}, Case{false, 80, true}, Case{false, 160, true},
        Case{false, 7, false}, Case{true, 1, true}, Case{true, 8, true}, Case{true, 40, true},
        Case{true, 120, true}, Case{true, 6, false}}) {
    const std::vector<std::uint8_t> bytes = jpeg(image, c.colour, c.interval);
    ASSERT_LT(restart_marker(bytes, 0), bytes.size()) << "the encoder wrote restart markers";
    EncodedFrame whole;
    ASSERT_TRUE(whole.reset(V4L2_PIX_FMT_MJPEG, w, h, 0, bytes.data(), bytes.size()));
    ASSERT_NE(whole.all(), nullptr);
    EXPECT_EQ(whole.cut_decodes(), 0u) << "the whole frame is decoded as it is";
    const cv::Mat reference = whole.all()->clone();
    const int mcu = c.colour ? 16 : 8;
    for (const cv::Rect want : {cv::Rect(203, 157, 90, 70), cv::Rect(0, 0, 17, 9), cv::Rect(590, 430, 46, 46),
                                cv::Rect(333, 5, 1, 1), cv::Rect(0, 200, 636, 40)}) {
      const std::string what = "colour " + std::to_string(c.colour) + " interval " +
                               std::to_string(c.interval) + " window " + std::to_string(want.x) + "," +
                               std::to_string(want.y);
      EncodedFrame part;
      ASSERT_TRUE(part.reset(V4L2_PIX_FMT_MJPEG, w, h, 0, bytes.data(), bytes.size()));
      cv::Rect got;
      const cv::Mat* win = part.window(want, got);
      ASSERT_NE(win, nullptr) << what;
      EXPECT_EQ(part.cut_decodes(), c.cut ? 1u : 0u) << what;
      EXPECT_EQ(got & want, want) << what;
      EXPECT_EQ(got.x % mcu, 0) << what;
      EXPECT_LT(want.x - got.x, mcu) << what;
      EXPECT_EQ(got.y, want.y) << what;
      EXPECT_EQ(got.height, want.height) << what;
      EXPECT_EQ(cv::norm((*win)(got), reference(got), cv::NORM_INF), 0) << what;
    }
  }
}

// A marker out of its sequence, or a marker missing, inside or above the window: the window is refused as
// the whole frame is. Data broken inside the window's own intervals: refused too.
TEST(FrameDecoder, AJpegWhoseRestartMarkersAreWrongIsRefusedInItsWindow) {
  const std::vector<std::uint8_t> good = jpeg(textured(640, 480), false, 4);
  const cv::Rect want(200, 240, 60, 40);  // MCU rows 30-34, columns 25-32: intervals 606-608, 626-628, ...
  auto refused = [&](const std::vector<std::uint8_t>& bytes) {
    EncodedFrame f;
    cv::Rect got;
    return f.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bytes.data(), bytes.size()) &&
           f.window(want, got) == nullptr;
  };
  EXPECT_FALSE(refused(good));
  for (const int n : {3, 605}) {  // above the window, inside it
    std::vector<std::uint8_t> renumbered = good;
    const std::size_t at = restart_marker(renumbered, n);
    ASSERT_LT(at, renumbered.size());
    renumbered[at + 1] = static_cast<std::uint8_t>(0xD0 + (n + 3) % 8);
    EXPECT_TRUE(refused(renumbered)) << "marker " << n << " renumbered";
    std::vector<std::uint8_t> missing = good;
    missing.erase(missing.begin() + static_cast<std::ptrdiff_t>(at),
                  missing.begin() + static_cast<std::ptrdiff_t>(at) + 2);
    EXPECT_TRUE(refused(missing)) << "marker " << n << " missing";
  }
  std::vector<std::uint8_t> broken = good;
  const std::size_t from = restart_marker(broken, 626) + 2, to = restart_marker(broken, 627);  // interval 627
  ASSERT_LT(from + 4, to);
  for (std::size_t i = from; i < to; ++i) broken[i] = 0xFF;
  EXPECT_TRUE(refused(broken)) << "an interval of the window broken";
  // A JPEG larger than the camera said: refused, its intervals never placed outside the frame.
  EncodedFrame small;
  ASSERT_TRUE(small.reset(V4L2_PIX_FMT_MJPEG, 320, 240, 0, good.data(), good.size()));
  cv::Rect got;
  EXPECT_EQ(small.window({200, 200, 60, 30}, got), nullptr);
  EXPECT_EQ(small.cut_decodes(), 0u);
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
