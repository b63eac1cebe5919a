#include "dockline/sonar_detector/fls_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace dockline::sonar_detector {
namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("fls_detector: " + what);
}

void check_axes(const cv::Mat& img, const std::vector<float>& az, const std::vector<float>& rg) {
  require(img.type() == CV_8UC1, "image must be CV_8UC1");
  require(static_cast<int>(az.size()) == img.cols, "azimuths.size() != image cols");
  require(static_cast<int>(rg.size()) == img.rows, "ranges.size() != image rows");
}

// atan2 with |error| < 1e-5 rad: a fraction of a beam, and ~4x faster than std::atan2.
inline float fast_atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (mx == 0.0f) return 0.0f;
  const float a = mn / mx, s = a * a;
  float r = ((((((-0.0117212f * s + 0.05265332f) * s - 0.11643287f) * s + 0.19354346f) * s -
              0.33262347f) * s + 0.99997726f) * a);
  if (ay > ax) r = 1.57079637f - r;
  if (x < 0) r = 3.14159274f - r;
  return y < 0 ? -r : r;
}

// Median of the unmasked pixels within ±n beams on one row, widening until one is found.
uint8_t fill_value(const uint8_t* row, const uint8_t* mrow, int cols, int c, int n) {
  std::array<uint8_t, 64> v{};
  for (int w = n; w <= cols; w *= 2) {
    int k = 0;
    for (int d = 1; d <= w && k < 64; ++d) {
      if (c - d >= 0 && !mrow[c - d]) v[k++] = row[c - d];
      if (c + d < cols && !mrow[c + d] && k < 64) v[k++] = row[c + d];
    }
    if (k > 0) {
      std::nth_element(v.begin(), v.begin() + k / 2, v.begin() + k);
      return v[k / 2];
    }
  }
  return row[c];
}

}  // namespace

// --- AxisLut -------------------------------------------------------------------------------

AxisLut::AxisLut(const std::vector<float>& axis) : axis_(axis) {
  const int n = static_cast<int>(axis.size());
  require(n >= 2, "an axis needs at least two values");
  for (int i = 1; i < n; ++i) require(axis[i] > axis[i - 1], "axis values must increase");
  const int m = std::max(4 * n, 256);
  v0_ = axis.front();
  const double step = (static_cast<double>(axis.back()) - axis.front()) / (m - 1);
  inv_step_ = static_cast<float>(1.0 / step);
  last_ = static_cast<float>(m - 1);
  lut_.resize(m);
  int j = 0;
  for (int g = 0; g < m; ++g) {
    const double v = axis.front() + g * step;
    while (j < n - 2 && axis[j + 1] < v) ++j;
    const double f = (v - axis[j]) / (static_cast<double>(axis[j + 1]) - axis[j]);
    lut_[g] = static_cast<float>(std::clamp(j + f, 0.0, n - 1.0));
  }
}

float AxisLut::value(float index) const {
  const int n = static_cast<int>(axis_.size());
  const float i = std::clamp(index, 0.0f, static_cast<float>(n - 1));
  const int i0 = std::min(static_cast<int>(i), n - 2);
  const float f = i - static_cast<float>(i0);
  return axis_[i0] + f * (axis_[i0 + 1] - axis_[i0]);
}

// --- Step 1: Hough masking -------------------------------------------------------------------

void mask_constant_azimuth(const cv::Mat& img, const MaskParams& p, cv::Mat& out,
                           std::vector<MaskedLine>* lines) {
  require(img.type() == CV_8UC1 && !img.empty(), "mask: image must be non-empty CV_8UC1");
  const int rows = img.rows, cols = img.cols;
  img.copyTo(out);
  if (lines) lines->clear();

  // Hough points: pixels brighter than background_ratio × their row's mean (the noise floor
  // grows with range, so a global level would favour the far rows).
  cv::Mat row_mean;
  cv::reduce(img, row_mean, 1, cv::REDUCE_AVG, CV_32F);
  thread_local cv::Mat points, line_mask;
  points.create(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    const uint8_t* s = img.ptr<uint8_t>(r);
    uint8_t* d = points.ptr<uint8_t>(r);
    const float level = std::max(1.0f, row_mean.at<float>(r) * static_cast<float>(p.background_ratio));
    const int li = static_cast<int>(std::min(255.0f, level));
    for (int c = 0; c < cols; ++c) d[c] = s[c] > li ? 255 : 0;
  }

  const int votes = std::max(2, static_cast<int>(std::ceil(p.min_votes_fraction * rows)));
  std::vector<cv::Vec3f> found, found2;
  // Two angle windows: near 0 (leaning one way) and near pi (leaning the other way).
  cv::HoughLines(points, found, 1.0, p.theta_step, votes, 0, 0, 0.0, p.angle_tolerance);
  cv::HoughLines(points, found2, 1.0, p.theta_step, votes, 0, 0, kPi - p.angle_tolerance,
                 kPi - 0.5 * p.theta_step);
  found.insert(found.end(), found2.begin(), found2.end());
  if (found.empty()) return;
  std::sort(found.begin(), found.end(), [](const cv::Vec3f& a, const cv::Vec3f& b) { return a[2] > b[2]; });

  line_mask.create(rows, cols, CV_8UC1);
  line_mask.setTo(0);
  bool any = false;
  std::vector<int> xs(rows);
  for (const auto& l : found) {
    const float rho = l[0], theta = l[1];
    const float ct = std::cos(theta), st = std::sin(theta);
    double sum = 0, bg = 0;
    int n = 0, support = 0;
    for (int r = 0; r < rows; ++r) {
      const int x = static_cast<int>(std::lround((rho - r * st) / ct));
      xs[r] = x;
      if (x < 0 || x >= cols) continue;
      sum += img.at<uint8_t>(r, x);
      bg += row_mean.at<float>(r);
      // Support not explained by a stronger line already accepted.
      support += points.at<uint8_t>(r, x) != 0 && line_mask.at<uint8_t>(r, x) == 0;
      ++n;
    }
    // A stripe is also found at neighbouring (rho, theta) cells; those lack new support.
    if (n == 0 || bg <= 0 || support < votes) continue;
    const float contrast = static_cast<float>(sum / bg);
    if (contrast < p.min_contrast) continue;
    for (int r = 0; r < rows; ++r)
      if (xs[r] >= 0 && xs[r] < cols) line_mask.at<uint8_t>(r, xs[r]) = 255;
    any = true;
    if (lines) lines->push_back({rho, theta, static_cast<int>(l[2]), contrast});
  }
  if (!any) return;

  for (int r = 0; r < rows; ++r) {
    const uint8_t* s = img.ptr<uint8_t>(r);
    const uint8_t* m = line_mask.ptr<uint8_t>(r);
    uint8_t* d = out.ptr<uint8_t>(r);
    for (int c = 0; c < cols; ++c)
      if (m[c]) d[c] = fill_value(s, m, cols, c, p.neighbour_columns);
  }
}

cv::Mat mask_constant_azimuth(const cv::Mat& img, const MaskParams& p,
                              std::vector<MaskedLine>* lines) {
  cv::Mat out;
  mask_constant_azimuth(img, p, out, lines);
  return out;
}

// --- Step 2: motion-compensated averaging ----------------------------------------------------

PolarWarp::PolarWarp(const std::vector<float>& azimuths, const std::vector<float>& ranges,
                     const SonarMount& mount)
    : az_(azimuths), rg_(ranges), mount_(mount) {
  cos_az_.resize(azimuths.size());
  sin_az_.resize(azimuths.size());
  for (size_t j = 0; j < azimuths.size(); ++j) {
    cos_az_[j] = std::cos(azimuths[j]);
    sin_az_[j] = std::sin(azimuths[j]);
  }
}

bool PolarWarp::matches(const std::vector<float>& azimuths,
                        const std::vector<float>& ranges) const {
  return azimuths == az_.axis() && ranges == rg_.axis();
}

void PolarWarp::average(const cv::Mat& prev, const Pose& prev_pose, const cv::Mat& cur,
                        const Pose& cur_pose, cv::Mat& out, int row_limit) const {
  const int rows = cur.rows, cols = cur.cols;
  require(prev.size() == cur.size() && prev.type() == CV_8UC1 && cur.type() == CV_8UC1,
          "average: frames must be CV_8UC1 of one size");
  require(cols == static_cast<int>(cos_az_.size()) && rows == static_cast<int>(rg_.axis().size()),
          "average: axes do not match the image");
  out.create(rows, cols, CV_8UC1);
  const int rows_all = rows;
  const int rows_avg = row_limit < 0 ? rows : std::min(row_limit, rows);
  if (rows_avg < rows_all) cur.rowRange(rows_avg, rows_all).copyTo(out.rowRange(rows_avg, rows_all));

  // Current sonar frame -> previous sonar frame, a 2-D rigid transform p' = R p + t (eq. (4)):
  // sonar -> body (mount) -> NED (current pose) -> body (previous pose) -> sonar (mount).
  const double dyaw = cur_pose.yaw - prev_pose.yaw;
  const double cp = std::cos(prev_pose.yaw), sp = std::sin(prev_pose.yaw);
  const double dn = cur_pose.north - prev_pose.north, de = cur_pose.east - prev_pose.east;
  // Previous-body coordinates of the current body origin.
  const double tbx = cp * dn + sp * de, tby = -sp * dn + cp * de;
  const double cd = std::cos(dyaw), sd = std::sin(dyaw);
  const double cm = std::cos(mount_.yaw), sm = std::sin(mount_.yaw);
  // Current sonar point s: body b = Rm s + m; previous body b' = Rd b + tb; previous sonar
  // s' = Rm^T (b' - m). So s' = Rm^T Rd Rm s + Rm^T (Rd m + tb - m); Rm^T Rd Rm = Rd in 2-D.
  const double ux = cd * mount_.x - sd * mount_.y + tbx - mount_.x;
  const double uy = sd * mount_.x + cd * mount_.y + tby - mount_.y;
  const float tx = static_cast<float>(cm * ux + sm * uy);
  const float ty = static_cast<float>(-sm * ux + cm * uy);
  const float rc = static_cast<float>(cd), rs = static_cast<float>(sd);
  const bool rotation_only = std::fabs(tx) < 1e-9f && std::fabs(ty) < 1e-9f;

  const std::vector<float>& rg = rg_.axis();
  const std::vector<float>& az = az_.axis();
  thread_local std::vector<float> beam_index;
  beam_index.resize(cols);
  if (rotation_only) {
    // θ' = θ + dyaw for every bin: one lookup per beam.
    for (int j = 0; j < cols; ++j)
      beam_index[j] = az_.index(static_cast<float>(az[j] + dyaw));
  }
  const int last_row = rows - 1;
  auto exact = [&](int i, int j, float& fi, float& fj) {
    if (rotation_only) {
      fi = static_cast<float>(i);
      fj = beam_index[j];
      return;
    }
    const float r = rg[i];
    const float x = r * cos_az_[j], y = r * sin_az_[j];
    const float x2 = rc * x - rs * y + tx, y2 = rs * x + rc * y + ty;
    fi = rg_.index(std::sqrt(x2 * x2 + y2 * y2));
    fj = fi < 0 ? -1.0f : az_.index(fast_atan2(y2, x2));
  };
  // The mapping is smooth along a beam: exact every kStep rows, linear in between (exact for
  // pure rotations and for translations along the beam; elsewhere far below a bin).
  constexpr int kStep = 8;
  thread_local std::vector<float> fa_i, fa_j, fb_i, fb_j;
  fa_i.resize(cols), fa_j.resize(cols), fb_i.resize(cols), fb_j.resize(cols);
  for (int j = 0; j < cols; ++j) exact(0, j, fa_i[j], fa_j[j]);
  // Map of the previous-image position of every current pixel (outside: far off the image),
  // then cv::remap with BORDER_TRANSPARENT onto a copy of cur, so outside keeps cur.
  thread_local cv::Mat map_x, map_y, warped;
  map_x.create(std::max(rows_avg, 1), cols, CV_32FC1);
  map_y.create(std::max(rows_avg, 1), cols, CV_32FC1);
  constexpr float kOutside = -100.0f;
  thread_local std::vector<int> outside;
  for (int i_start = 0; i_start < rows_avg; i_start += kStep) {
    const int i_end = std::min(i_start + kStep, last_row);
    const int span = std::max(1, i_end - i_start);
    outside.clear();
    for (int j = 0; j < cols; ++j) {
      exact(i_end, j, fb_i[j], fb_j[j]);
      // Both ends inside: every row between is (the segment lies in the index box).
      if (!(fa_i[j] >= 0 && fa_j[j] >= 0 && fb_i[j] >= 0 && fb_j[j] >= 0)) outside.push_back(j);
    }
    for (int i = i_start; i < std::min(i_start + kStep, rows_avg); ++i) {
      const float w = static_cast<float>(i - i_start) / span;
      float* mx = map_x.ptr<float>(i);
      float* my = map_y.ptr<float>(i);
      const float* ai = fa_i.data();
      const float* aj = fa_j.data();
      const float* bi = fb_i.data();
      const float* bj = fb_j.data();
      for (int j = 0; j < cols; ++j) {  // branch-free, vectorised
        mx[j] = aj[j] + w * (bj[j] - aj[j]);
        my[j] = ai[j] + w * (bi[j] - ai[j]);
      }
      for (int j : outside) {
        float fi, fj;
        exact(i, j, fi, fj);
        if (fi < 0 || fj < 0) fi = fj = kOutside;
        mx[j] = fj;
        my[j] = fi;
      }
    }
    std::swap(fa_i, fb_i);
    std::swap(fa_j, fb_j);
  }
  cur.copyTo(warped);
  if (rows_avg > 0) {
    cv::Mat dst = warped.rowRange(0, rows_avg);
    cv::remap(prev, dst, map_x.rowRange(0, rows_avg), map_y.rowRange(0, rows_avg), cv::INTER_LINEAR,
              cv::BORDER_TRANSPARENT);
  }
  for (int i = 0; i < rows_avg; ++i) {
    const uint8_t* c = cur.ptr<uint8_t>(i);
    const uint8_t* v = warped.ptr<uint8_t>(i);
    uint8_t* o = out.ptr<uint8_t>(i);
    for (int j = 0; j < cols; ++j) o[j] = static_cast<uint8_t>((c[j] + v[j] + 1) >> 1);  // eq. (3)
  }
}

cv::Mat average_motion_compensated(const cv::Mat& prev, const Pose& prev_pose,
                                   const cv::Mat& cur, const Pose& cur_pose,
                                   const std::vector<float>& azimuths,
                                   const std::vector<float>& ranges, const SonarMount& mount) {
  check_axes(cur, azimuths, ranges);
  cv::Mat out;
  PolarWarp(azimuths, ranges, mount).average(prev, prev_pose, cur, cur_pose, out);
  return out;
}

// --- Step 3 ----------------------------------------------------------------------------------

void median_blur(const cv::Mat& img, int kernel, cv::Mat& out) {
  if (kernel <= 1) {
    img.copyTo(out);
    return;
  }
  cv::medianBlur(img, out, kernel);
}

// --- Step 4: histogram threshold -------------------------------------------------------------

int adaptive_threshold(const cv::Mat& img, int max_bin, const ThresholdParams& p) {
  require(img.type() == CV_8UC1, "threshold: image must be CV_8UC1");
  const int rows = std::clamp(max_bin, 1, img.rows);
  std::array<double, 256> h{};
  for (int r = 0; r < rows; ++r) {
    const uint8_t* s = img.ptr<uint8_t>(r);
    for (int c = 0; c < img.cols; ++c) h[s[c]] += 1;
  }
  // Background peak: mode of the lightly smoothed histogram, refined on the raw one.
  int mode = 0;
  double best = -1;
  for (int v = 0; v < 256; ++v) {
    double s = 0;
    for (int d = -2; d <= 2; ++d) s += h[std::clamp(v + d, 0, 255)];
    if (s > best) best = s, mode = v;
  }
  for (int d = -2; d <= 2; ++d) {
    const int v = std::clamp(mode + d, 0, 255);
    if (h[v] > h[mode]) mode = v;
  }
  // Spread: half width at half maximum on the bright side (targets lie there, but they are
  // a small fraction of the pixels, so the half-maximum crossing belongs to the background).
  int v = mode;
  while (v < 255 && h[v + 1] >= 0.5 * h[mode]) ++v;
  const double hwhm = (v - mode) + 0.5;
  const double sigma = hwhm / 1.1774;
  const int t = static_cast<int>(std::lround(mode + p.k_sigma * sigma));
  return std::clamp(std::max(t, mode + p.min_offset), 0, 254);
}

// --- Step 5: connected components ------------------------------------------------------------

std::vector<Component> find_components(const cv::Mat& binary, const cv::Mat& intensity,
                                       const std::vector<float>& azimuths,
                                       const std::vector<float>& ranges,
                                       const ComponentParams& p) {
  check_axes(intensity, azimuths, ranges);
  require(binary.size() == intensity.size() && binary.type() == CV_8UC1,
          "components: binary must be CV_8UC1 of the image size");
  // Labels only (Spaghetti), statistics in one pass of our own: OpenCV's WithStats variants
  // cost 3-10x more on large, mostly empty images.
  thread_local cv::Mat labels;
  const int n = cv::connectedComponents(binary, labels, 8, CV_32S, cv::CCL_SPAGHETTI);
  struct Acc {
    double sum = 0, sr = 0, sc = 0;
    int px = 0, r0 = std::numeric_limits<int>::max(), r1 = -1, c0 = std::numeric_limits<int>::max(), c1 = -1;
  };
  thread_local std::vector<Acc> acc;
  acc.assign(n, Acc{});
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const uint8_t* s = intensity.ptr<uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (!l[c]) continue;
      Acc& a = acc[l[c]];
      a.sum += s[c];
      a.sr += r;
      a.sc += c;
      ++a.px;
      a.r0 = std::min(a.r0, r), a.r1 = std::max(a.r1, r);
      a.c0 = std::min(a.c0, c), a.c1 = std::max(a.c1, c);
    }
  }
  const AxisLut az(azimuths), rg(ranges);
  const float dr = (ranges.back() - ranges.front()) / (ranges.size() - 1);
  const float da = (azimuths.back() - azimuths.front()) / (azimuths.size() - 1);
  std::vector<Component> out;
  for (int k = 1; k < n; ++k) {
    const Acc& a = acc[k];
    const int px = a.px;
    if (px < p.min_pixels) continue;
    Component b;
    b.pixels = px;
    b.col0 = a.c0, b.col1 = a.c1, b.row0 = a.r0, b.row1 = a.r1;
    b.range = rg.value(static_cast<float>(a.sr / px));
    b.azimuth = az.value(static_cast<float>(a.sc / px));
    b.x = b.range * std::cos(b.azimuth);
    b.y = b.range * std::sin(b.azimuth);
    // One bin / beam of extent for the pixel itself.
    b.range_extent = ranges[b.row1] - ranges[b.row0] + dr;
    b.azimuth_extent = azimuths[b.col1] - azimuths[b.col0] + da;
    b.cross_range_extent = b.range * b.azimuth_extent;
    b.area = static_cast<float>(px) * dr * b.range * da;
    b.mean_intensity = static_cast<float>(a.sum / px);
    out.push_back(b);
  }
  if (static_cast<int>(out.size()) > p.max_components) {
    std::partial_sort(out.begin(), out.begin() + p.max_components, out.end(),
                      [](const Component& a, const Component& b) { return a.pixels > b.pixels; });
    out.resize(p.max_components);
  }
  return out;
}

// --- Step 6: hierarchical agglomerative clustering -------------------------------------------

std::vector<Cluster> cluster(const std::vector<Component>& components, double distance_threshold,
                             Linkage linkage) {
  const int n = static_cast<int>(components.size());
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i) members[i] = {i};
  std::vector<double> d(static_cast<size_t>(n) * n, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = components[i].x - components[j].x, dy = components[i].y - components[j].y;
      d[i * n + j] = d[j * n + i] = std::hypot(dx, dy);
    }
  std::vector<char> alive(n, 1);
  for (;;) {
    int bi = -1, bj = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (!alive[i]) continue;
      for (int j = i + 1; j < n; ++j)
        if (alive[j] && d[i * n + j] < best) best = d[i * n + j], bi = i, bj = j;
    }
    if (bi < 0 || best > distance_threshold) break;
    // Lance-Williams update of the merged cluster's distances.
    const double ni = static_cast<double>(members[bi].size()), nj = static_cast<double>(members[bj].size());
    for (int k = 0; k < n; ++k) {
      if (!alive[k] || k == bi || k == bj) continue;
      const double dik = d[bi * n + k], djk = d[bj * n + k];
      const double v = linkage == Linkage::kSingle ? std::min(dik, djk) : (ni * dik + nj * djk) / (ni + nj);
      d[bi * n + k] = d[k * n + bi] = v;
    }
    members[bi].insert(members[bi].end(), members[bj].begin(), members[bj].end());
    alive[bj] = 0;
  }

  std::vector<Cluster> out;
  for (int i = 0; i < n; ++i) {
    if (!alive[i]) continue;
    Cluster c;
    c.members = members[i];
    std::sort(c.members.begin(), c.members.end());
    const Component& f = components[c.members.front()];
    c.row0 = f.row0, c.row1 = f.row1, c.col0 = f.col0, c.col1 = f.col1;
    double px = 0, sx = 0, sy = 0, si = 0, area = 0;
    float rmin = f.range - 0.5f * f.range_extent, rmax = f.range + 0.5f * f.range_extent;
    float amin = f.azimuth - 0.5f * f.azimuth_extent, amax = f.azimuth + 0.5f * f.azimuth_extent;
    for (int m : c.members) {
      const Component& b = components[m];
      px += b.pixels;
      sx += b.pixels * b.x;
      sy += b.pixels * b.y;
      si += b.pixels * b.mean_intensity;
      area += b.area;
      c.row0 = std::min(c.row0, b.row0), c.row1 = std::max(c.row1, b.row1);
      c.col0 = std::min(c.col0, b.col0), c.col1 = std::max(c.col1, b.col1);
      rmin = std::min(rmin, b.range - 0.5f * b.range_extent);
      rmax = std::max(rmax, b.range + 0.5f * b.range_extent);
      amin = std::min(amin, b.azimuth - 0.5f * b.azimuth_extent);
      amax = std::max(amax, b.azimuth + 0.5f * b.azimuth_extent);
    }
    c.pixels = static_cast<int>(px);
    c.x = static_cast<float>(sx / px);
    c.y = static_cast<float>(sy / px);
    c.range = std::hypot(c.x, c.y);
    c.azimuth = std::atan2(c.y, c.x);
    c.range_extent = rmax - rmin;
    c.azimuth_extent = amax - amin;
    c.cross_range_extent = c.range * c.azimuth_extent;
    c.area = static_cast<float>(area);
    c.mean_intensity = static_cast<float>(si / px);
    out.push_back(std::move(c));
  }
  return out;
}

// --- Step 7: dock size match -----------------------------------------------------------------

std::vector<float> match_dock(const std::vector<Cluster>& clusters, const DockSize& dock) {
  std::vector<float> score;
  score.reserve(clusters.size());
  for (const Cluster& c : clusters) {
    const double major = std::max(c.range_extent, c.cross_range_extent);
    double size = 1.0;
    if (major < dock.min_extent) size = std::exp(-(dock.min_extent - major) / dock.extent_tolerance);
    if (major > dock.max_extent) size = std::exp(-(major - dock.max_extent) / dock.extent_tolerance);
    score.push_back(static_cast<float>(size * std::clamp(c.mean_intensity / 255.0, 0.0, 1.0)));
  }
  return score;
}

// --- Step 8: tracker -------------------------------------------------------------------------

DockTracker::DockTracker(const TrackerParams& p) : p_(p) {
  require(p.gate > 0, "tracker.gate must be > 0");
  require(p.min_hits >= 1, "tracker.min_hits must be >= 1");
  require(p.max_misses >= 0, "tracker.max_misses must be >= 0");
  require(p.position_gain > 0 && p.position_gain <= 1, "tracker.position_gain must be in (0, 1]");
  require(p.quality_decay > 0 && p.quality_decay < 1, "tracker.quality_decay must be in (0, 1)");
  require(p.max_tracks >= 1, "tracker.max_tracks must be >= 1");
}

void DockTracker::reset() {
  tracks_.clear();
  tracked_id_ = -1;
}

int DockTracker::update(std::vector<Candidate>& cands) {
  // Greedy association, strongest candidates first.
  std::vector<int> order(cands.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return cands[a].score > cands[b].score; });
  std::vector<char> used(tracks_.size(), 0);
  for (Track& t : tracks_) t.quality *= p_.quality_decay;
  for (int ci : order) {
    Candidate& c = cands[ci];
    c.track_id = -1;
    c.is_tracked = false;
    int best = -1;
    double bd = p_.gate;
    for (size_t k = 0; k < tracks_.size(); ++k) {
      if (used[k]) continue;
      const double d = std::hypot(c.north - tracks_[k].north, c.east - tracks_[k].east);
      if (d <= bd) bd = d, best = static_cast<int>(k);
    }
    if (best >= 0) {
      Track& t = tracks_[best];
      t.north += p_.position_gain * (c.north - t.north);
      t.east += p_.position_gain * (c.east - t.east);
      ++t.hits;
      t.misses = -1;  // set to 0 below
      t.quality += c.score;
      used[best] = 1;
      c.track_id = t.id;
    }
  }
  // Then new tracks, so that a newcomer never takes the slot of a track seen again.
  for (int ci : order) {
    Candidate& c = cands[ci];
    if (c.track_id >= 0) continue;
    if (c.score >= p_.min_score) {
      const Track fresh{next_id_++, c.north, c.east, 1, -1, c.score};
      if (static_cast<int>(tracks_.size()) < p_.max_tracks) {
        tracks_.push_back(fresh);
        used.push_back(1);
        c.track_id = fresh.id;
      } else {
        // Full: a stronger newcomer replaces the weakest unassociated track.
        int weakest = -1;
        for (size_t k = 0; k < tracks_.size(); ++k)
          if (!used[k] && tracks_[k].id != tracked_id_ &&
              (weakest < 0 || tracks_[k].quality < tracks_[weakest].quality))
            weakest = static_cast<int>(k);
        if (weakest >= 0 && tracks_[weakest].quality < c.score) {
          tracks_[weakest] = fresh;
          used[weakest] = 1;
          c.track_id = fresh.id;
        }
      }
    }
  }
  for (Track& t : tracks_) ++t.misses;
  std::erase_if(tracks_, [&](const Track& t) { return t.misses > p_.max_misses; });

  tracked_id_ = -1;
  double best_q = -1;
  for (const Track& t : tracks_)
    if (t.hits >= p_.min_hits && t.quality > best_q) best_q = t.quality, tracked_id_ = t.id;
  int idx = -1;
  for (size_t i = 0; i < cands.size(); ++i)
    if (tracked_id_ >= 0 && cands[i].track_id == tracked_id_) {
      cands[i].is_tracked = true;
      idx = static_cast<int>(i);
    }
  return idx;
}

// --- FlsDetector -----------------------------------------------------------------------------

FlsDetector::FlsDetector(const FlsDetectorParams& p) : p_(p), tracker_(p.tracker) {
  const MaskParams& m = p.mask;
  require(m.background_ratio > 1, "mask.background_ratio must be > 1");
  require(m.angle_tolerance > 0 && m.angle_tolerance <= kPi / 4, "mask.angle_tolerance must be in (0, pi/4]");
  require(m.theta_step > 0 && m.theta_step <= m.angle_tolerance, "mask.theta_step must be in (0, angle_tolerance]");
  require(m.min_votes_fraction > 0 && m.min_votes_fraction <= 1, "mask.min_votes_fraction must be in (0, 1]");
  require(m.min_contrast >= 1, "mask.min_contrast must be >= 1");
  require(m.neighbour_columns >= 1 && m.neighbour_columns <= 32, "mask.neighbour_columns must be 1..32");
  require(p.median_kernel >= 1 && p.median_kernel <= 15 && p.median_kernel % 2 == 1,
          "median_kernel must be odd, 1..15");
  require(p.max_range > 0, "max_range must be > 0");
  require(p.threshold.k_sigma > 0, "threshold.k_sigma must be > 0");
  require(p.threshold.min_offset >= 1 && p.threshold.min_offset <= 254, "threshold.min_offset must be 1..254");
  require(p.components.min_pixels >= 1, "components.min_pixels must be >= 1");
  require(p.components.max_components >= 1, "components.max_components must be >= 1");
  require(p.cluster_distance > 0, "cluster_distance must be > 0");
  require(p.dock.min_extent > 0 && p.dock.max_extent > p.dock.min_extent,
          "dock extents must satisfy 0 < min_extent < max_extent");
  require(p.dock.extent_tolerance > 0, "dock.extent_tolerance must be > 0");
}

void FlsDetector::reset() {
  have_prev_ = false;
  tracker_.reset();
}

Result FlsDetector::process(const cv::Mat& img, const std::vector<float>& az,
                            const std::vector<float>& ranges, const Pose& pose) {
  Result r;
  process(img, az, ranges, pose, r);
  return r;
}

void FlsDetector::process(const cv::Mat& img, const std::vector<float>& az,
                          const std::vector<float>& ranges, const Pose& pose, Result& out) {
  check_axes(img, az, ranges);
  if (warp_.empty() || !warp_.front().matches(az, ranges)) {
    warp_.clear();
    warp_.emplace_back(az, ranges, p_.mount);
    have_prev_ = false;
  }
  if (p_.mask_enabled) {
    mask_constant_azimuth(img, p_.mask, masked_, &lines_);
  } else {
    img.copyTo(masked_);
    lines_.clear();
  }
  // Only rows up to max_range (plus the median's reach) are detected on; the rest are copied.
  const int max_bin = static_cast<int>(std::upper_bound(ranges.begin(), ranges.end(),
                                                        static_cast<float>(p_.max_range)) - ranges.begin());
  const int work_rows = std::min(img.rows, max_bin + p_.median_kernel);
  if (p_.averaging_enabled && have_prev_ && prev_.size() == masked_.size())
    warp_.front().average(prev_, prev_pose_, masked_, pose, averaged_, work_rows);
  else
    masked_.copyTo(averaged_);
  masked_.copyTo(prev_);
  prev_pose_ = pose;
  have_prev_ = true;

  blurred_.create(averaged_.size(), CV_8UC1);
  if (work_rows < img.rows) averaged_.rowRange(work_rows, img.rows).copyTo(blurred_.rowRange(work_rows, img.rows));
  if (work_rows > 0) {
    cv::Mat dst = blurred_.rowRange(0, work_rows);
    median_blur(averaged_.rowRange(0, work_rows), p_.median_kernel, dst);
  }
  out.threshold = adaptive_threshold(blurred_, max_bin, p_.threshold);
  binary_.create(blurred_.size(), CV_8UC1);
  binary_.setTo(0);
  if (max_bin > 0) {
    const cv::Rect roi(0, 0, blurred_.cols, max_bin);
    cv::threshold(blurred_(roi), binary_(roi), out.threshold, 255, cv::THRESH_BINARY);
  }

  const auto comps = find_components(binary_, blurred_, az, ranges, p_.components);
  const auto clusters = cluster(comps, p_.cluster_distance, p_.linkage);
  const auto scores = match_dock(clusters, p_.dock);

  out.candidates.clear();
  const double cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
  const double cm = std::cos(p_.mount.yaw), sm = std::sin(p_.mount.yaw);
  for (size_t i = 0; i < clusters.size(); ++i) {
    const Cluster& c = clusters[i];
    Candidate k;
    k.range = c.range;
    k.azimuth = c.azimuth;
    k.range_extent = c.range_extent;
    k.azimuth_extent = c.azimuth_extent;
    k.cross_range_extent = c.cross_range_extent;
    k.area = c.area;
    k.mean_intensity = c.mean_intensity;
    k.score = scores[i];
    const double bx = p_.mount.x + cm * c.x - sm * c.y, by = p_.mount.y + sm * c.x + cm * c.y;
    k.north = pose.north + cy * bx - sy * by;
    k.east = pose.east + sy * bx + cy * by;
    out.candidates.push_back(k);
  }
  out.tracked = tracker_.update(out.candidates);
  out.masked_lines = static_cast<int>(lines_.size());
  if (p_.debug_images) {
    masked_.copyTo(out.masked);
    averaged_.copyTo(out.averaged);
    blurred_.copyTo(out.blurred);
    binary_.copyTo(out.binary);
  }
}

}  // namespace dockline::sonar_detector
