#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

#include "dockline/sonar_detector/fls_detector.hpp"

namespace sd = dockline::sonar_detector;

namespace {
constexpr double kDeg = std::numbers::pi / 180;

// Uniform axes: 129 beams over ±32° (beam 64 at 0°, 0.5° apart), bins 0.5 m + 0.1 m · i.
std::vector<float> azimuths(int n = 129, double step = 0.5 * kDeg) {
  std::vector<float> a(n);
  for (int j = 0; j < n; ++j) a[j] = static_cast<float>((j - (n - 1) / 2) * step);
  return a;
}
std::vector<float> ranges(int n = 300, double r0 = 0.5, double step = 0.1) {
  std::vector<float> r(n);
  for (int i = 0; i < n; ++i) r[i] = static_cast<float>(r0 + step * i);
  return r;
}

cv::Mat noise(int rows, int cols, double mean, double sigma, uint64_t seed) {
  cv::Mat img(rows, cols, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::NORMAL, mean, sigma);
  return img;
}
}  // namespace

TEST_CASE("Hough masking removes a constant-azimuth stripe and keeps a compact target",
          "[fls_detector]") {
  cv::Mat img = noise(300, 129, 30, 3, 1);
  img.col(40).setTo(90);                                  // stripe over all ranges
  img(cv::Rect(80, 100, 8, 12)).setTo(200);               // compact target
  std::vector<sd::MaskedLine> lines;
  const cv::Mat out = sd::mask_constant_azimuth(img, {}, &lines);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].rho == Approx(40).margin(0.5));
  CHECK(cv::mean(out.col(40))[0] < 40);                    // back to the background
  CHECK(cv::countNonZero(out(cv::Rect(80, 100, 8, 12)) != 200) == 0);
  CHECK(cv::countNonZero(out.colRange(0, 40) != img.colRange(0, 40)) == 0);
}

TEST_CASE("Hough masking keeps a stripe crossing a target at target level", "[fls_detector]") {
  cv::Mat img = noise(300, 129, 30, 3, 2);
  img(cv::Rect(50, 100, 10, 10)).setTo(200);
  img.col(55).setTo(90);
  const cv::Mat out = sd::mask_constant_azimuth(img);
  CHECK(out.at<uint8_t>(105, 55) == 200);  // neighbours inside the target
  CHECK(out.at<uint8_t>(20, 55) < 45);
}

TEST_CASE("motion-compensated averaging aligns a pure forward translation", "[fls_detector]") {
  const auto az = azimuths();
  const auto rg = ranges();
  cv::Mat prev(300, 129, CV_8UC1, cv::Scalar(10)), cur = prev.clone();
  prev.at<uint8_t>(150, 64) = 200;  // 15.5 m dead ahead
  cur.at<uint8_t>(130, 64) = 200;   // 2.0 m closer after moving 2 m north (yaw 0)
  const sd::Pose p0{0, 0, 0}, p1{2.0, 0, 0};
  const cv::Mat avg = sd::average_motion_compensated(prev, p0, cur, p1, az, rg);
  CHECK(avg.at<uint8_t>(130, 64) == 200);
  CHECK(avg.at<uint8_t>(150, 64) == 10);
}

TEST_CASE("motion-compensated averaging aligns a translation with a heading", "[fls_detector]") {
  // Yaw 90° (facing east), moving 1 m east: the same as moving forward.
  const auto az = azimuths();
  const auto rg = ranges();
  cv::Mat prev(300, 129, CV_8UC1, cv::Scalar(10)), cur = prev.clone();
  prev.at<uint8_t>(100, 64) = 200;
  cur.at<uint8_t>(90, 64) = 200;
  const double y = 90 * kDeg;
  const cv::Mat avg = sd::average_motion_compensated(prev, {5, 5, y}, cur, {5, 6, y}, az, rg);
  CHECK(avg.at<uint8_t>(90, 64) == 200);
}

TEST_CASE("motion-compensated averaging aligns a pure rotation", "[fls_detector]") {
  const auto az = azimuths();
  const auto rg = ranges();
  cv::Mat prev(300, 129, CV_8UC1, cv::Scalar(10)), cur = prev.clone();
  // Turning right by 5° (10 beams) moves a fixed target 10 beams to the left.
  prev.at<uint8_t>(120, 80) = 200;
  cur.at<uint8_t>(120, 70) = 200;
  const cv::Mat avg =
      sd::average_motion_compensated(prev, {1, 2, 0.3}, cur, {1, 2, 0.3 + 5 * kDeg}, az, rg);
  CHECK(avg.at<uint8_t>(120, 70) == 200);
  CHECK(avg.at<uint8_t>(120, 80) == 10);
  // Beams whose previous azimuth lies outside the fan keep the current pixel.
  cv::Mat cur2 = cur.clone();
  cur2.at<uint8_t>(50, 125) = 100;
  const cv::Mat avg2 =
      sd::average_motion_compensated(prev, {1, 2, 0.3}, cur2, {1, 2, 0.3 + 5 * kDeg}, az, rg);
  CHECK(avg2.at<uint8_t>(50, 125) == 100);
}

TEST_CASE("averaging halves a one-frame spike", "[fls_detector]") {
  const auto az = azimuths();
  const auto rg = ranges();
  cv::Mat prev(300, 129, CV_8UC1, cv::Scalar(20)), cur = prev.clone();
  cur.at<uint8_t>(200, 30) = 220;
  const cv::Mat avg = sd::average_motion_compensated(prev, {}, cur, {}, az, rg);
  CHECK(avg.at<uint8_t>(200, 30) == 120);
}

TEST_CASE("histogram threshold sits between background and target peaks", "[fls_detector]") {
  cv::Mat img = noise(300, 129, 40, 4, 3);
  img(cv::Rect(10, 10, 30, 30)).setTo(150);
  img(cv::Rect(60, 200, 40, 20)).setTo(160);
  const int t = sd::adaptive_threshold(img, 300);
  CHECK(t > 40 + 2 * 4);
  CHECK(t < 150);
  // Rows past max_bin are ignored: a brighter far background does not raise it.
  cv::Mat far = img.clone();
  far.rowRange(250, 300).setTo(120);
  CHECK(sd::adaptive_threshold(far, 250) == sd::adaptive_threshold(img, 250));
}

namespace {
sd::Component at(float x, float y) {
  sd::Component c;
  c.x = x, c.y = y;
  c.range = std::hypot(x, y);
  c.azimuth = std::atan2(y, x);
  c.range_extent = 0.2f;
  c.azimuth_extent = 0.01f;
  c.pixels = 4;
  c.mean_intensity = 200;
  return c;
}
}  // namespace

TEST_CASE("clustering joins fragments within the distance and separates two docks",
          "[fls_detector]") {
  // Dock A: three fragments along 2.6 m; dock B 10 m away: two fragments.
  const std::vector<sd::Component> comps{at(20, 0), at(21.2, 0.3), at(22.4, 0.1),
                                         at(20, 10), at(20.5, 10.8)};
  for (auto linkage : {sd::Linkage::kSingle, sd::Linkage::kAverage}) {
    const auto cl = sd::cluster(comps, 3.0, linkage);
    REQUIRE(cl.size() == 2);
    const auto& a = cl[0].members.size() == 3 ? cl[0] : cl[1];
    const auto& b = cl[0].members.size() == 3 ? cl[1] : cl[0];
    CHECK(a.members == std::vector<int>{0, 1, 2});
    CHECK(b.members == std::vector<int>{3, 4});
    CHECK(a.x == Approx((20 + 21.2 + 22.4) / 3).epsilon(1e-5));
    CHECK(a.range_extent == Approx(22.4 - 20 + 0.2).margin(0.05));
  }
  CHECK(sd::cluster(comps, 0.5).size() == 5);
}

TEST_CASE("dock matching prefers a dock-sized bright cluster", "[fls_detector]") {
  sd::Cluster dock, speck, wall;
  dock.range_extent = 1.4f, dock.cross_range_extent = 2.6f, dock.mean_intensity = 200;
  speck.range_extent = 0.02f, speck.cross_range_extent = 0.03f, speck.mean_intensity = 200;
  wall.range_extent = 0.5f, wall.cross_range_extent = 15.0f, wall.mean_intensity = 200;
  const auto s = sd::match_dock({dock, speck, wall}, {});
  CHECK(s[0] == Approx(200.0 / 255));
  CHECK(s[1] < s[0]);
  CHECK(s[2] < 0.01f * s[0]);
}

TEST_CASE("detector tracks a dock blob over pings and ignores spikes and stripes",
          "[fls_detector]") {
  const int beams = 257, bins = 400;
  const auto az = azimuths(beams, 0.5 * kDeg);
  const auto rg = ranges(bins, 0.5, 0.1);
  // Dock in NED: a 1.4 × 2.0 m rectangle centred at (22, 3).
  const double dock_n = 22, dock_e = 3;
  sd::FlsDetectorParams params;
  params.max_range = 35;
  sd::FlsDetector det(params);
  cv::RNG rng(7);
  sd::Result res;
  for (int ping = 0; ping < 6; ++ping) {
    const sd::Pose pose{0.4 * ping, 0.05 * ping, 0.02 * ping};
    cv::Mat img = noise(bins, beams, 30, 6, 100 + ping);
    for (int s : {20, 90, 200}) img.col(s) += cv::Scalar(50);  // stripes
    for (int i = 0; i < bins; ++i)
      for (int j = 0; j < beams; ++j) {
        const double x = rg[i] * std::cos(az[j]), y = rg[i] * std::sin(az[j]);
        const double n = pose.north + std::cos(pose.yaw) * x - std::sin(pose.yaw) * y;
        const double e = pose.east + std::sin(pose.yaw) * x + std::cos(pose.yaw) * y;
        if (std::fabs(n - dock_n) < 0.7 && std::fabs(e - dock_e) < 1.0) img.at<uint8_t>(i, j) = 200;
      }
    const int si = rng.uniform(20, bins - 20), sj = rng.uniform(20, beams - 20);
    img(cv::Rect(sj, si, 2, 3)).setTo(255);  // one-ping spike
    res = det.process(img, az, rg, pose);
    if (ping >= 3) {
      INFO("ping " << ping);
      REQUIRE(res.tracked >= 0);
      const auto& c = res.candidates[res.tracked];
      CHECK(c.is_tracked);
      CHECK(c.north == Approx(dock_n).margin(0.3));
      CHECK(c.east == Approx(dock_e).margin(0.3));
      const double dx = dock_n - pose.north, dy = dock_e - pose.east;
      CHECK(c.range == Approx(std::hypot(dx, dy)).margin(0.3));
      CHECK(c.azimuth == Approx(std::atan2(dy, dx) - pose.yaw).margin(1 * kDeg));
      CHECK(res.masked_lines >= 3);
      for (const auto& k : res.candidates) {
        const double spike_r = rg[si], spike_a = az[sj];
        CHECK(std::hypot(k.range - spike_r, k.range * (k.azimuth - spike_a)) > 1.0);
      }
    }
  }
}

TEST_CASE("detector refuses bad parameters", "[fls_detector]") {
  sd::FlsDetectorParams p;
  p.median_kernel = 4;
  CHECK_THROWS_AS(sd::FlsDetector(p), std::invalid_argument);
  p = {};
  p.dock.max_extent = 0.05;
  CHECK_THROWS_AS(sd::FlsDetector(p), std::invalid_argument);
}

TEST_CASE("tracker reports a persistent candidate, not one-ping ones", "[fls_detector]") {
  sd::TrackerParams tp;
  tp.max_tracks = 2;
  sd::DockTracker tr(tp);
  int idx = -1;
  for (int ping = 0; ping < 5; ++ping) {
    sd::Candidate dock, flash;
    dock.north = 10 + 0.05 * ping, dock.east = 2, dock.score = 0.5f;
    flash.north = -20 + 7 * ping, flash.east = 30, flash.score = 0.9f;  // new place every ping
    std::vector<sd::Candidate> c{flash, dock};
    idx = tr.update(c);
    if (ping < 2) CHECK(idx == -1);  // min_hits = 3
    if (ping >= 2) {
      REQUIRE(idx == 1);
      CHECK(c[1].is_tracked);
      CHECK_FALSE(c[0].is_tracked);
    }
  }
  CHECK(tr.tracked_id() >= 1);
}
