// The PNG encoder against an independent decoder (OpenCV's imgcodecs, libpng underneath): every
// pixel of the decoded image equals the encoded one, for images that exercise each row filter.
#include "wmrid/report/png.hpp"

#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

using wmrid::plot::EncodePng;

void ExpectRoundTrip(const cv::Mat& bgr) {
  const std::vector<std::uint8_t> png = EncodePng(bgr);
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(back.empty());
  ASSERT_EQ(back.type(), CV_8UC3);
  ASSERT_EQ(back.size(), bgr.size());
  EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0.0);
}

TEST(EncodePng, RandomNoiseDecodesExactly) {
  cv::Mat img(37, 53, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  ExpectRoundTrip(img);
}

TEST(EncodePng, DrawingDecodesExactly) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::line(img, {0, 0}, {319, 239}, cv::Scalar(200, 30, 10), 2, cv::LINE_AA);
  cv::circle(img, {160, 120}, 50, cv::Scalar(0, 128, 255), -1, cv::LINE_AA);
  for (int y = 0; y < img.rows; ++y) img.at<cv::Vec3b>(y, 5) = cv::Vec3b(y, 255 - y, 7);
  ExpectRoundTrip(img);
}

TEST(EncodePng, GradientsDecodeExactly) {
  cv::Mat img(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(4 * x, 4 * y, 2 * (x + y));
  }
  ExpectRoundTrip(img);
}

TEST(EncodePng, OnePixel) { ExpectRoundTrip(cv::Mat(1, 1, CV_8UC3, cv::Scalar(1, 2, 3))); }

TEST(EncodePng, RefusesOtherTypes) {
  EXPECT_THROW(EncodePng(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC1)), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32FC3)), std::invalid_argument);
}

}  // namespace
