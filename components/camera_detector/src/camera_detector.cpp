#include "dockline/camera_detector/camera_detector.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dockline::camera_detector {

Direction pixel_direction(const Intrinsics& in, const cv::Point2d& px) { return in.angles(px.x, px.y); }

namespace {
// OpenCV's form of the camera model, for solvePnP and projectPoints.
cv::Matx33d camera_matrix(const PinholeCamera& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }
std::vector<double> distortion(const PinholeCamera& c) { return {c.dist.begin(), c.dist.end()}; }
}  // namespace

int bayer_to_bgr_code(std::string_view enc) {
  if (enc == "bayer_rggb8") return cv::COLOR_BayerBG2BGR;
  if (enc == "bayer_bggr8") return cv::COLOR_BayerRG2BGR;
  if (enc == "bayer_gbrg8") return cv::COLOR_BayerGR2BGR;
  if (enc == "bayer_grbg8") return cv::COLOR_BayerGB2BGR;
  return -1;
}

namespace {
// What both views share: nullopt for a frame the detector does not handle; -1 for mono8
// (`v.grey` is the frame); else the cvtColor code that debayers it to BGR.
std::optional<int> debayer_code(const cv::Mat& raw, std::string_view enc, FrameViews& v) {
  if (raw.type() != CV_8UC1) return std::nullopt;
  if (enc == "mono8") {
    v.grey = raw;
    return -1;
  }
  const int code = bayer_to_bgr_code(enc);
  if (code < 0) return std::nullopt;
  return code;
}
}  // namespace

std::optional<FrameViews> frame_views(const cv::Mat& raw, std::string_view enc) {
  FrameViews v;
  const auto code = debayer_code(raw, enc, v);
  if (!code) return std::nullopt;
  if (*code < 0) return v;
  cv::cvtColor(raw, v.bgr, *code);
  cv::cvtColor(v.bgr, v.grey, cv::COLOR_BGR2GRAY);
  return v;
}

std::optional<FrameViews> frame_views(const cv::Mat& raw, std::string_view enc, const cv::Rect& colour) {
  FrameViews v;
  const auto code = debayer_code(raw, enc, v);
  if (!code) return std::nullopt;
  if (*code < 0) return v;
  // cv::COLOR_Bayer??2BGR + 40 is the same mosaic's ??2GRAY (OpenCV's code table).
  static_assert(cv::COLOR_BayerBG2GRAY - cv::COLOR_BayerBG2BGR == cv::COLOR_BayerRG2GRAY - cv::COLOR_BayerRG2BGR);
  cv::cvtColor(raw, v.grey, *code - cv::COLOR_BayerBG2BGR + cv::COLOR_BayerBG2GRAY);
  if (colour.area() == 0) return v;  // no colour wanted: no BGR view
  // An even origin keeps the mosaic's phase; 4 px of margin keep the debayering's
  // neighbourhood inside the window the same as in a whole-frame debayer.
  const cv::Rect full(0, 0, raw.cols, raw.rows);
  const int x0 = std::max(0, (colour.x - 4) & ~1), y0 = std::max(0, (colour.y - 4) & ~1);
  const int x1 = std::min(raw.cols, colour.x + colour.width + 4), y1 = std::min(raw.rows, colour.y + colour.height + 4);
  const cv::Rect r = cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)) & full;
  v.bgr.create(raw.rows, raw.cols, CV_8UC3);
  if (r.width >= 2 && r.height >= 2) {
    cv::Mat part;
    cv::cvtColor(raw(r), part, *code);
    part.copyTo(v.bgr(r));
  }
  return v;
}

std::vector<LedBlob> detect_leds(const cv::Mat& image, const std::optional<cv::Rect>& roi, const LedParams& p,
                                 const Intrinsics& in) {
  cv::Rect r = roi.value_or(cv::Rect(0, 0, image.cols, image.rows)) & cv::Rect(0, 0, image.cols, image.rows);
  std::vector<LedBlob> out;
  if (r.area() == 0) return out;
  cv::Mat view = image(r), mask;
  if (view.channels() == 3) {
    cv::Mat hsv;
    cv::cvtColor(view, hsv, cv::COLOR_BGR2HSV);
    cv::Mat coloured, saturated;
    cv::inRange(hsv, cv::Scalar(p.h_min, p.s_min, p.v_min), cv::Scalar(p.h_max, 255, 255), coloured);
    cv::inRange(hsv, cv::Scalar(0, 0, p.v_saturated), cv::Scalar(180, 255, 255), saturated);
    mask = coloured | saturated;
  } else {
    // A mono camera has no hue: brightness alone (V = grey level).
    cv::threshold(view, mask, p.v_min - 1, 255, cv::THRESH_BINARY);
  }
  if (p.open_px > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * p.open_px + 1, 2 * p.open_px + 1}));
  if (p.close_px > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * p.close_px + 1, 2 * p.close_px + 1}));
  cv::Mat labels, stats, cents;
  int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  cv::Mat grey;
  if (view.channels() == 3) cv::cvtColor(view, grey, cv::COLOR_BGR2GRAY);
  else grey = view;
  for (int i = 1; i < n; ++i) {
    double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < p.min_area_px || area > p.max_area_px) continue;
    int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP), w, h);
    double mean = cv::mean(grey(box), labels(box) == i)[0];
    double fill = area / std::max(1, w * h);
    LedBlob b;
    b.px = {cents.at<double>(i, 0) + r.x, cents.at<double>(i, 1) + r.y};
    b.area = area;
    b.dir = pixel_direction(in, b.px);
    b.score = mean / 255.0 * fill * std::log1p(area);
    out.push_back(b);
  }
  std::sort(out.begin(), out.end(), [](const LedBlob& a, const LedBlob& b) { return a.score > b.score; });
  return out;
}

struct MarkerDetector::Impl {
  cv::Ptr<cv::aruco::Dictionary> dict;
  cv::Ptr<cv::aruco::DetectorParameters> params;
};

MarkerDetector::MarkerDetector(const MarkerParams& p) : impl_(std::make_unique<Impl>()) {
  impl_->dict = cv::aruco::getPredefinedDictionary(p.dictionary);
  impl_->params = cv::aruco::DetectorParameters::create();
  impl_->params->useAruco3Detection = p.aruco3;
  if (p.subpixel) impl_->params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
}

MarkerDetector::~MarkerDetector() = default;

std::vector<Marker> MarkerDetector::detect(const cv::Mat& gray, const std::optional<cv::Rect>& roi) const {
  cv::Rect r = roi.value_or(cv::Rect(0, 0, gray.cols, gray.rows)) & cv::Rect(0, 0, gray.cols, gray.rows);
  std::vector<Marker> out;
  if (r.area() == 0) return out;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray(r), impl_->dict, corners, ids, impl_->params);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    Marker m{ids[i], {}};
    for (int k = 0; k < 4; ++k) m.corners[k] = corners[i][k] + cv::Point2f(static_cast<float>(r.x), static_cast<float>(r.y));
    out.push_back(m);
  }
  return out;
}

DockPose estimate_dock_pose(const std::vector<Marker>& markers, const DockGeometry& g, const Intrinsics& cam) {
  const cv::Matx33d K = camera_matrix(cam);
  const std::vector<double> dist = distortion(cam);
  DockPose pose;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (auto& m : markers) {
    auto it = std::find(g.marker_ids.begin(), g.marker_ids.end(), m.id);
    if (it == g.marker_ids.end()) continue;  // not one of the dock's markers
    int idx = static_cast<int>(it - g.marker_ids.begin());
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d c = g.marker_corner(idx, k);
      obj.emplace_back(c.x(), c.y(), c.z());
      img.emplace_back(m.corners[k].x, m.corners[k].y);
    }
    ++pose.markers_used;
  }
  if (pose.markers_used == 0) return pose;
  cv::Mat rvec, tvec;
  bool ok;
  if (pose.markers_used == 1) {
    // One planar square: IPPE is the right solver (and unique up to its known ambiguity).
    std::vector<cv::Point3d> o = obj;
    ok = cv::solvePnP(o, img, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE);
  } else {
    ok = cv::solvePnP(obj, img, K, dist, rvec, tvec, false, cv::SOLVEPNP_SQPNP);
    if (ok) cv::solvePnPRefineLM(obj, img, K, dist, rvec, tvec);
  }
  if (!ok) return pose;
  std::vector<cv::Point2d> proj;
  cv::Mat J;
  cv::projectPoints(obj, rvec, tvec, K, dist, proj, J);
  double ss = 0;
  for (std::size_t i = 0; i < img.size(); ++i) ss += std::pow(cv::norm(proj[i] - img[i]), 2);
  const double dof = std::max<double>(1, 2.0 * static_cast<double>(img.size()) - 6);
  pose.reprojection_error = std::sqrt(ss / static_cast<double>(img.size()));
  // Covariance of (t, r) from the Jacobian of the projection: sigma^2 (J^T J)^-1, with
  // sigma from the residual (floored at 0.3 px: corner noise never vanishes).
  double sigma2 = std::max(ss / dof, 0.09);
  cv::Mat Jrt;
  cv::hconcat(J.colRange(3, 6), J.colRange(0, 3), Jrt);  // [translation, rotation]
  cv::Mat info = Jrt.t() * Jrt;
  cv::Mat cov = info.inv(cv::DECOMP_SVD) * sigma2;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) pose.covariance(a, b) = cov.at<double>(a, b);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) Re(a, b) = R.at<double>(a, b);
  pose.T_cam_comp.linear() = Re;
  pose.T_cam_comp.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  pose.valid = true;
  return pose;
}

}  // namespace dockline::camera_detector
