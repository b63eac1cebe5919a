#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "dockline/sim/fls_model.hpp"

using dockline::sim::FlsConfig;
using dockline::sim::FlsModel;
using dockline::sim::FlsScene;
using dockline::sim::Plane;
using dockline::sim::Scatterer;

namespace {
constexpr double kDeg = std::numbers::pi / 180;

Eigen::Vector3f polar(double r, double azimuth, double elevation) {
  return Eigen::Vector3f(static_cast<float>(r * std::cos(azimuth) * std::cos(elevation)),
                         static_cast<float>(r * std::sin(azimuth) * std::cos(elevation)),
                         static_cast<float>(r * std::sin(elevation)));  // eq. (1)
}

// A small patch facing the sonar, bright enough to see, too faint to saturate.
Scatterer facing_patch(const Eigen::Vector3f& p, float area = 0.001f) {
  return {p, -p.normalized(), 1.0f, area};
}

// No artifacts, so a test sees only the one it switches on.
FlsConfig quiet() {
  FlsConfig c;
  c.stripe_count = 0;
  c.spikes_per_ping = 0;
  c.dvl_burst_probability = 0;
  return c;
}

std::vector<double> column_means(const cv::Mat& img, int row_begin, int row_end) {
  cv::Mat m;
  cv::reduce(img.rowRange(row_begin, row_end), m, 0, cv::REDUCE_AVG, CV_64F);
  return std::vector<double>(m.begin<double>(), m.end<double>());
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::vector<int> outlier_columns(const std::vector<double>& means, double factor) {
  const double med = median(means);
  std::vector<int> cols;
  for (size_t j = 0; j < means.size(); ++j)
    if (means[j] > factor * med) cols.push_back(static_cast<int>(j));
  return cols;
}

cv::Mat render(const FlsModel& m, const FlsScene& scene, uint64_t ping) {
  cv::Mat out;
  m.render(scene, ping, out);
  return out;
}

cv::Mat render_clean(const FlsModel& m, const FlsScene& scene) {
  cv::Mat out;
  m.render_clean(scene, out);
  return out;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && std::memcmp(a.data, b.data, a.total()) == 0;
}

int blob_count(const cv::Mat& img, int threshold) {
  cv::Mat labels;
  return cv::connectedComponents(img > threshold, labels, 8) - 1;
}
}  // namespace

TEST_CASE("the image is bins x beams, 8-bit, with symmetric increasing beams", "[fls]") {
  const FlsModel m(FlsConfig{});
  const FlsConfig& c = m.config();
  const cv::Mat img = render(m, FlsScene{}, 0);
  CHECK(img.type() == CV_8UC1);
  CHECK(img.rows == c.bins);
  CHECK(img.cols == c.beams);
  CHECK(img.isContinuous());

  const auto& az = m.beam_azimuths();
  REQUIRE(az.size() == static_cast<size_t>(c.beams));
  CHECK(std::is_sorted(az.begin(), az.end()));
  for (size_t j = 0; j < az.size(); ++j) CHECK(az[j] == Approx(-az[az.size() - 1 - j]).margin(1e-6));
  CHECK(az.front() == Approx(-c.fov_h / 2 + m.beam_width() / 2));
  CHECK(m.beam_width() == Approx(c.fov_h / c.beams));

  const auto& rg = m.bin_ranges();
  REQUIRE(rg.size() == static_cast<size_t>(c.bins));
  CHECK(rg.front() == Approx(c.min_range));
  CHECK(rg.back() == Approx(c.max_range));
  CHECK(m.range_resolution() == Approx((c.max_range - c.min_range) / (c.bins - 1)));
  CHECK(m.max_ping_rate() == Approx(1500.0 / 120.0));
}

TEST_CASE("a target towards -y appears in the left columns, row = bin", "[fls]") {
  const FlsModel m(quiet());
  FlsScene scene;
  scene.scatterers.push_back(facing_patch(Eigen::Vector3f(20, -5, 0)));
  const cv::Mat img = render_clean(m, scene);
  cv::Point at;
  cv::minMaxLoc(img, nullptr, nullptr, nullptr, &at);
  CHECK(at.x < m.config().beams / 2);
  CHECK(img.data[at.y * m.config().beams + at.x] == img.at<uint8_t>(at.y, at.x));
  CHECK(std::abs(at.y - m.bin_of(std::hypot(20.0, 5.0))) <= 1);
}

TEST_CASE("a point target appears at its range and bearing", "[fls]") {
  const FlsModel m(quiet());
  struct Case {
    double r, az_deg, el_deg;
  };
  const auto c = GENERATE(Case{10, 0, 0}, Case{25, -40, 5}, Case{40, 30, -7}, Case{58, -60, 2},
                          Case{59.9, 64, 0}, Case{3, -63, -9}, Case{1, 10, 0});
  CAPTURE(c.r, c.az_deg, c.el_deg);
  FlsScene scene;
  scene.scatterers.push_back(facing_patch(polar(c.r, c.az_deg * kDeg, c.el_deg * kDeg)));
  const cv::Mat img = render_clean(m, scene);
  double peak = 0;
  cv::Point at;
  cv::minMaxLoc(img, nullptr, &peak, nullptr, &at);
  CHECK(peak > 0);
  CHECK(peak < 255);  // not saturated, so the maximum is where the echo peaks

  const int bin = m.bin_of(c.r), beam = m.beam_of(c.az_deg * kDeg);
  REQUIRE(bin >= 0);
  REQUIRE(beam >= 0);
  CHECK(std::abs(at.y - bin) <= 1);
  CHECK(std::abs(at.x - beam) <= 1);
  // bin_of / beam_of return the nearest centre.
  CHECK(std::fabs(m.bin_ranges()[bin] - c.r) <= m.range_resolution() / 2 + 1e-4);
  CHECK(std::fabs(m.beam_azimuths()[beam] - c.az_deg * kDeg) <= m.beam_width() / 2 + 1e-6);
}

TEST_CASE("bin_of and beam_of are -1 outside the image", "[fls]") {
  const FlsModel m(FlsConfig{});
  CHECK(m.bin_of(0.1) == -1);
  CHECK(m.bin_of(61) == -1);
  CHECK(m.bin_of(0.5) == 0);
  CHECK(m.bin_of(60) == m.config().bins - 1);
  CHECK(m.beam_of(-66 * kDeg) == -1);
  CHECK(m.beam_of(66 * kDeg) == -1);
  CHECK(m.beam_of(-65 * kDeg + 1e-9) == 0);
  CHECK(m.beam_of(65 * kDeg - 1e-9) == m.config().beams - 1);
}

TEST_CASE("nothing is seen outside the vertical lobe, behind the sonar or out of range", "[fls]") {
  const FlsModel m(quiet());  // the lobe is rendered to vertical_extent x fov_v / 2
  const double edge = m.config().vertical_extent * 10.0 + 0.5;
  FlsScene scene;
  scene.scatterers.push_back(facing_patch(polar(20, 0, static_cast<float>(edge * kDeg)), 0.1f));
  scene.scatterers.push_back(facing_patch(polar(20, 5 * kDeg, static_cast<float>(-edge * kDeg)), 0.1f));
  scene.scatterers.push_back(facing_patch(Eigen::Vector3f(-10, 0, 0), 0.1f));
  scene.scatterers.push_back(facing_patch(polar(20, 70 * kDeg, 0), 0.1f));
  scene.scatterers.push_back(facing_patch(polar(65, 0, 0), 0.1f));
  scene.scatterers.push_back(facing_patch(polar(0.2, 0, 0), 0.1f));
  CHECK(cv::countNonZero(render_clean(m, scene)) == 0);
}

TEST_CASE("the vertical lobe: -3 dB at the nominal fan's edge, weaker beyond, nothing past the rendered extent", "[fls]") {
  auto peak = [](const FlsModel& m, double elev_deg) {
    FlsScene scene;
    scene.scatterers.push_back(facing_patch(polar(15, 0, static_cast<float>(elev_deg * kDeg)), 0.02f));
    cv::Mat img;
    m.render_clean(scene, img);
    double mx = 0;
    cv::minMaxLoc(img, nullptr, &mx);
    return mx;
  };
  FlsConfig c = quiet();
  c.vertical_extent = 2.0;  // the main lobe out to 20°
  const FlsModel wide(c);
  const double on = peak(wide, 0), edge = peak(wide, 9.9), beyond = peak(wide, 15), far = peak(wide, 19.5);
  REQUIRE(on > 20);
  // Pixels are amplitude-like (display gamma 0.5): -3 dB power = x 0.71.
  CHECK(edge == Approx(on * std::sqrt(0.5)).margin(3));
  CHECK(beyond > 0);
  CHECK(beyond < edge);
  CHECK(far < beyond);
  c.vertical_extent = 1.0;  // cut at the nominal fan
  const FlsModel cut(c);
  CHECK(peak(cut, 9.9) == Approx(edge).margin(1));
  CHECK(peak(cut, 10.5) == 0);
}

TEST_CASE("a surface facing away from the sonar returns nothing, an omnidirectional one does", "[fls]") {
  const FlsModel m(quiet());
  const Eigen::Vector3f p(15, 2, 1);
  FlsScene away;
  away.scatterers.push_back({p, p.normalized(), 1.0f, 0.01f});
  CHECK(cv::countNonZero(render_clean(m, away)) == 0);
  FlsScene omni;
  omni.scatterers.push_back({p, Eigen::Vector3f::Zero(), 1.0f, 0.01f});
  CHECK(cv::countNonZero(render_clean(m, omni)) > 0);
}

TEST_CASE("seabed returns begin where the lower edge of the fan meets it", "[fls]") {
  const FlsModel m(quiet());
  const double altitude = 3.0;
  FlsScene scene;
  scene.planes.push_back(Plane{Eigen::Vector3d(0, 0, -1), -altitude, 0.3f});  // z = 3 m, water above
  const cv::Mat img = render_clean(m, scene);
  // Lower edge of the rendered lobe at φ = +extent x 10° (z down): r = altitude / sin φ.
  const double r_edge = altitude / std::sin(m.config().vertical_extent * 10 * kDeg);
  const int first_expected =
      static_cast<int>(std::ceil((r_edge - m.config().min_range) / m.range_resolution()));
  for (int j = 0; j < img.cols; j += 37) {
    CAPTURE(j);
    int first = -1;
    for (int b = 0; b < img.rows && first < 0; ++b)
      if (img.at<uint8_t>(b, j) > 0) first = b;
    CHECK(std::abs(first - first_expected) <= 1);
    CHECK(cv::countNonZero(img.col(j).rowRange(first_expected + 1, img.rows)) == img.rows - first_expected - 1);
  }
}

TEST_CASE("a wall hides the seabed and the targets behind it", "[fls]") {
  const FlsModel m(quiet());
  FlsScene scene;
  scene.planes.push_back(Plane{Eigen::Vector3d(0, 0, -1), -3.0, 0.3f});   // seabed 3 m below
  scene.planes.push_back(Plane{Eigen::Vector3d(-1, 0, 0), -30.0, 0.3f});  // wall at x = 30 m
  scene.scatterers.push_back(facing_patch(Eigen::Vector3f(40, 0, 0), 0.1f));
  const cv::Mat img = render_clean(m, scene);
  const int centre = m.config().beams / 2;
  const int wall_bin = m.bin_of(30.0);
  CHECK(img.at<uint8_t>(wall_bin + 1, centre) > 0);  // the wall itself
  const int behind = m.bin_of(30.0 / std::cos(m.config().vertical_extent * 10 * kDeg)) + 2;
  CHECK(cv::countNonZero(img.col(centre).rowRange(behind, img.rows)) == 0);
}

TEST_CASE("same seed and ping give identical bytes, another ping or seed other bytes", "[fls]") {
  FlsScene scene;
  scene.scatterers.push_back(facing_patch(Eigen::Vector3f(20, 1, 0)));
  scene.planes.push_back(Plane{Eigen::Vector3d(0, 0, -1), -4.0, 0.2f});
  FlsConfig c;
  c.dvl_burst_probability = 0.5;
  const FlsModel a(c), b(c);
  c.seed += 1;
  const FlsModel other_seed(c);
  CHECK(same_bytes(render(a, scene, 42), render(b, scene, 42)));
  CHECK(same_bytes(render(a, scene, 42), render(a, scene, 42)));
  CHECK_FALSE(same_bytes(render(a, scene, 42), render(a, scene, 43)));
  CHECK_FALSE(same_bytes(render(a, scene, 42), render(other_seed, scene, 42)));
}

TEST_CASE("the background is dark but not black, and grows with range and gain", "[fls]") {
  FlsConfig c = quiet();
  const FlsModel m(c);
  c.gain_db = 6;
  const FlsModel louder(c);
  const cv::Mat img = render(m, FlsScene{}, 3);
  const double near = cv::mean(img.rowRange(0, 50))[0], far = cv::mean(img.rowRange(450, 500))[0];
  CHECK(near > 3);
  CHECK(near < 25);
  CHECK(far > 1.5 * near);
  CHECK(far < 80);
  CHECK(cv::mean(render(louder, FlsScene{}, 3))[0] > 1.2 * cv::mean(img)[0]);
}

TEST_CASE("stripes: the configured number of beams stand out", "[fls]") {
  FlsConfig c = quiet();
  c.stripe_count = 6;
  const FlsModel m(c);
  for (uint64_t ping : {0, 1, 250, 1000}) {
    CAPTURE(ping);
    const cv::Mat img = render(m, FlsScene{}, ping);
    const auto cols = outlier_columns(column_means(img, 0, img.rows), 1.25);
    CHECK(std::abs(static_cast<int>(cols.size()) - 6) <= 1);
  }
}

TEST_CASE("stripes: their excess grows with range", "[fls]") {
  FlsConfig c = quiet();
  c.stripe_count = 6;
  const FlsModel m(c);
  const cv::Mat img = render(m, FlsScene{}, 5);
  const int half = img.rows / 2;
  const auto near = column_means(img, 0, half), far = column_means(img, half, img.rows);
  const auto cols = outlier_columns(column_means(img, 0, img.rows), 1.25);
  REQUIRE(cols.size() >= 5);
  const double near_med = median(near), far_med = median(far);
  for (int j : cols) {
    CAPTURE(j);
    CHECK(far[j] - far_med > near[j] - near_med);
  }
}

TEST_CASE("stripes: their excess grows with gain", "[fls]") {
  FlsConfig c = quiet();
  c.stripe_count = 6;
  const FlsModel m(c);
  c.gain_db = 6;
  const FlsModel louder(c);
  const auto quiet_means = column_means(render(m, FlsScene{}, 9), 0, c.bins);
  const auto loud_means = column_means(render(louder, FlsScene{}, 9), 0, c.bins);
  const auto cols = outlier_columns(quiet_means, 1.25);
  REQUIRE(cols.size() >= 5);
  const double quiet_med = median(quiet_means), loud_med = median(loud_means);
  for (int j : cols) {
    CAPTURE(j);
    CHECK(loud_means[j] - loud_med > 1.2 * (quiet_means[j] - quiet_med));
  }
}

TEST_CASE("stripes: they persist over consecutive pings and move over many", "[fls]") {
  FlsConfig c = quiet();
  c.stripe_count = 6;
  const FlsModel m(c);
  auto stripes = [&](uint64_t ping) {
    return outlier_columns(column_means(render(m, FlsScene{}, ping), 0, c.bins), 1.25);
  };
  const auto first = stripes(100), next = stripes(101), later = stripes(100 + 10 * c.stripe_persistence_pings);
  auto common = [](const std::vector<int>& a, const std::vector<int>& b) {
    return std::count_if(a.begin(), a.end(), [&](int j) { return std::find(b.begin(), b.end(), j) != b.end(); });
  };
  CHECK(common(first, next) >= 5);
  CHECK(common(first, later) <= 1);
}

TEST_CASE("no stripes configured: no outlier columns", "[fls]") {
  FlsConfig c;
  c.stripe_count = 0;
  const FlsModel m(c);
  for (uint64_t ping : {0, 7}) {
    const cv::Mat img = render(m, FlsScene{}, ping);
    CHECK(outlier_columns(column_means(img, 0, img.rows), 1.25).empty());
  }
}

TEST_CASE("spikes appear at the configured rate as small bright blobs", "[fls]") {
  FlsConfig c = quiet();
  const auto rate = GENERATE(5.0, 20.0);
  c.spikes_per_ping = rate;
  const FlsModel m(c);
  const int pings = 200;
  int blobs = 0;
  for (int p = 0; p < pings; ++p) blobs += blob_count(render(m, FlsScene{}, p), 150);
  // Poisson: the mean over 200 pings has a standard deviation of sqrt(rate / 200).
  CHECK(static_cast<double>(blobs) / pings == Approx(rate).margin(5 * std::sqrt(rate / pings) + 0.02 * rate));
  c.spikes_per_ping = 0;
  CHECK(blob_count(render(FlsModel(c), FlsScene{}, 0), 150) == 0);
}

TEST_CASE("spikes differ between pings", "[fls]") {
  FlsConfig c = quiet();
  c.spikes_per_ping = 20;
  const FlsModel m(c);
  const cv::Mat a = render(m, FlsScene{}, 10) > 150, b = render(m, FlsScene{}, 11) > 150;
  REQUIRE(cv::countNonZero(a) > 10);
  REQUIRE(cv::countNonZero(b) > 10);
  CHECK(cv::countNonZero(a & b) < cv::countNonZero(a) / 5);
}

TEST_CASE("a DVL burst raises one range band across all beams", "[fls]") {
  FlsConfig c = quiet();
  c.dvl_burst_probability = 1;
  const FlsModel m(c);
  const cv::Mat img = render(m, FlsScene{}, 4);
  cv::Mat rows;
  cv::reduce(img, rows, 1, cv::REDUCE_AVG, CV_64F);
  double peak = 0;
  cv::Point at;
  cv::minMaxLoc(rows, nullptr, &peak, nullptr, &at);
  CHECK(peak > 2 * cv::mean(img)[0]);
  // The band is lit across the fan: left, centre and right.
  const cv::Mat band = img.rowRange(std::max(0, at.y - 2), std::min(img.rows, at.y + 3));
  const int third = img.cols / 3;
  for (int k = 0; k < 3; ++k) CHECK(cv::mean(band.colRange(k * third, (k + 1) * third))[0] > 1.5 * cv::mean(img)[0]);
  c.dvl_burst_probability = 0;
  cv::reduce(render(FlsModel(c), FlsScene{}, 4), rows, 1, cv::REDUCE_AVG, CV_64F);
  cv::minMaxLoc(rows, nullptr, &peak);
  CHECK(peak < 2 * cv::mean(img)[0]);
}

// How often (of 10 pings) a bare docking component (cylinder 0.15 m x 0.4 m, 2 cm patches,
// reflectivity 0.3) stands out of the background at range r: brighter than 99.5 % of it.
int component_seen(const FlsModel& m, float r) {
  FlsScene scene;
  const Eigen::Vector3f centre(r, 0, 0);
  const float radius = 0.075f, height = 0.4f, step = 0.02f;
  const int around = static_cast<int>(2 * std::numbers::pi * radius / step);
  for (int k = 0; k < around; ++k)
    for (float z = -height / 2; z < height / 2; z += step) {
      const float a = static_cast<float>(2 * std::numbers::pi * k / around);
      const Eigen::Vector3f n(std::cos(a), std::sin(a), 0);
      scene.scatterers.push_back({centre + radius * n + Eigen::Vector3f(0, 0, z), n, 0.3f, step * step});
    }
  const int bin = m.bin_of(r - radius), beam = m.beam_of(0);
  int seen = 0;
  for (int p = 0; p < 10; ++p) {
    const cv::Mat img = render(m, scene, p);
    double target = 0;
    cv::minMaxLoc(img(cv::Rect(beam - 2, bin - 2, 5, 5)), nullptr, &target);
    cv::Mat band = img.rowRange(bin - 5, bin + 6).colRange(0, beam - 20).clone();
    std::vector<uint8_t> v(band.begin<uint8_t>(), band.end<uint8_t>());
    std::nth_element(v.begin(), v.begin() + v.size() * 995 / 1000, v.end());
    seen += target > v[v.size() * 995 / 1000];
  }
  return seen;
}

TEST_CASE("a bare docking component stands out at 15 m in clear water, and is lost at 50 m in the calibrated sea", "[fls]") {
  // Clear water (the model's defaults, config/scenarios/default.yaml's sonar).
  CHECK(component_seen(FlsModel(FlsConfig{}), 15) >= 9);
  // config/scenarios/sea.yaml's sonar, calibrated to Table 3 (the platform is seen to
  // 25-30 m there; the bare component, a far smaller target, not at 50 m).
  FlsConfig sea;
  sea.noise *= 3.0, sea.speckle = 1.0, sea.stripe_count = 10, sea.spikes_per_ping = 60, sea.dvl_burst_probability = 0.2;
  sea.echo_loss_db_per_m = 0.3;
  CHECK(component_seen(FlsModel(sea), 50) <= 3);
}

TEST_CASE("a bad configuration names the field", "[fls]") {
  auto message = [](auto edit) {
    FlsConfig c;
    edit(c);
    try {
      FlsModel m(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using Catch::Matchers::Contains;
  CHECK_NOTHROW(FlsModel(FlsConfig{}));
  CHECK_THAT(message([](FlsConfig& c) { c.beams = 0; }), Contains("FlsConfig.beams"));
  CHECK_THAT(message([](FlsConfig& c) { c.beams = 4096; }), Contains("FlsConfig.beams"));
  CHECK_THAT(message([](FlsConfig& c) { c.bins = 5000; }), Contains("FlsConfig.bins"));
  CHECK_THAT(message([](FlsConfig& c) { c.min_range = 0; }), Contains("FlsConfig.min_range"));
  CHECK_THAT(message([](FlsConfig& c) { c.max_range = 0.4; }), Contains("FlsConfig.max_range"));
  CHECK_THAT(message([](FlsConfig& c) { c.fov_h = 4; }), Contains("FlsConfig.fov_h"));
  CHECK_THAT(message([](FlsConfig& c) { c.fov_v = 0; }), Contains("FlsConfig.fov_v"));
  CHECK_THAT(message([](FlsConfig& c) { c.sound_speed = -1; }), Contains("FlsConfig.sound_speed"));
  CHECK_THAT(message([](FlsConfig& c) { c.speckle = 1.5; }), Contains("FlsConfig.speckle"));
  CHECK_THAT(message([](FlsConfig& c) { c.noise = std::nan(""); }), Contains("FlsConfig.noise"));
  CHECK_THAT(message([](FlsConfig& c) { c.stripe_count = 600; }), Contains("FlsConfig.stripe_count"));
  CHECK_THAT(message([](FlsConfig& c) { c.spikes_per_ping = -1; }), Contains("FlsConfig.spikes_per_ping"));
  CHECK_THAT(message([](FlsConfig& c) { c.dvl_burst_probability = 2; }),
             Contains("FlsConfig.dvl_burst_probability"));
  CHECK_THAT(message([](FlsConfig& c) { c.beam_spread = -1; }), Contains("FlsConfig.beam_spread"));
}
