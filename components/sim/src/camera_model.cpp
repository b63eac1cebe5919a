#include "dockline/sim/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <opencv2/aruco.hpp>

#include "dockline/base/rng.hpp"
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dockline::sim {
namespace {

constexpr int kLoFactor = 8;      // background grid: 1/8 of the image resolution
constexpr double kNear = 0.05;    // [m] objects closer than this are not drawn
constexpr int kTexBase = 512;     // marker plate texture: 8 cells of 64 px
constexpr int kNoiseTile = 1024;  // noise tiles [px]
constexpr int kNoiseBlock = 512;  // frame blocks that each take a random tile window
constexpr int kNoiseTiles = 4;

using Rgb = std::array<float, 3>;  // R, G, B

float luminance(const Rgb& c) { return 0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2]; }

// Colours normalised to unit luminance, so that mono renders the same brightness.
Rgb chroma(float r, float g, float b) {
  const float y = luminance({r, g, b});
  return {r / y, g / y, b / y};
}
const Rgb kWater = chroma(0.45f, 1.0f, 0.95f);   // coastal blue-green
const Rgb kSurface = chroma(0.85f, 1.0f, 1.0f);  // sky light through the surface
const Rgb kWhite{1.0f, 1.0f, 1.0f};
const Rgb kLed = chroma(0.35f, 1.0f, 0.75f);  // guiding LEDs and sun glints (cyan-green)

Rgb operator*(const Rgb& c, double k) { return {float(c[0] * k), float(c[1] * k), float(c[2] * k)}; }
Rgb operator+(const Rgb& a, const Rgb& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }


float sat8(float v) { return v < 0.f ? 0.f : (v > 255.f ? 255.f : v); }

// The frame being drawn: mono (channel = luminance) or an RGGB mosaic.
struct Target {
  cv::Mat& img;
  bool bayer;
  // The colour of channel at even and odd absolute x on row y.
  void row_colours(const Rgb& c, int y, float cc[2]) const {
    if (!bayer) {
      cc[0] = cc[1] = luminance(c);
    } else if ((y & 1) == 0) {
      cc[0] = c[0], cc[1] = c[1];
    } else {
      cc[0] = c[1], cc[1] = c[2];
    }
  }
};

// Alpha compositing in the ROI r of the frame (colours in DN):
// out = out·(1 - a) + c0·a + (c1 - c0)·sh, with a = alpha/255 and sh = shade/255 a shade
// premultiplied by alpha (none: sh = a, the flat colour c1).
void blend(Target& t, const cv::Rect& r, const cv::Mat& alpha, const cv::Mat* shade, const Rgb& c0,
           const Rgb& c1) {
  for (int y = 0; y < r.height; ++y) {
    uint8_t* o = t.img.ptr<uint8_t>(r.y + y) + r.x;
    const uint8_t* a = alpha.ptr<uint8_t>(y);
    const uint8_t* sh = shade ? shade->ptr<uint8_t>(y) : nullptr;
    float k0[2], k1[2];
    t.row_colours(c0, r.y + y, k0);
    t.row_colours(c1, r.y + y, k1);
    for (int x = 0; x < r.width; ++x) {
      if (a[x] == 0) continue;
      const int p = (r.x + x) & 1;
      const float av = a[x] * (1.f / 255.f);
      const float sv = sh ? sh[x] * (1.f / 255.f) : av;
      o[x] = uint8_t(sat8(o[x] * (1.f - av) + k0[p] * av + (k1[p] - k0[p]) * sv) + 0.5f);
    }
  }
}

// Additive light in the ROI r: out += gx[x]·gy[y]·c (a separable glow).
void add_glow(Target& t, const cv::Rect& r, const std::vector<float>& gx, const std::vector<float>& gy,
              const Rgb& c) {
  for (int y = 0; y < r.height; ++y) {
    uint8_t* o = t.img.ptr<uint8_t>(r.y + y) + r.x;
    float k[2];
    t.row_colours(c, r.y + y, k);
    k[0] *= gy[y];
    k[1] *= gy[y];
    for (int x = 0; x < r.width; ++x) {
      const int p = (r.x + x) & 1;
      o[x] = uint8_t(sat8(o[x] + k[p] * gx[x]) + 0.5f);
    }
  }
}

// Gaussian profile samples exp(-(i + off - c)² / 2σ²).
std::vector<float> gauss(int n, int off, double c, double sigma) {
  std::vector<float> g(n);
  const double k = -0.5 / (sigma * sigma);
  for (int i = 0; i < n; ++i) {
    const double d = i + off - c;
    g[i] = float(std::exp(k * d * d));
  }
  return g;
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d b = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(b).normalized();
}

[[noreturn]] void bad(const std::string& path, const std::string& key, const std::string& what) {
  throw std::runtime_error(path + ": " + key + ": " + what);
}

// A matrix node: OpenCV's !!opencv-matrix or ROS's plain {rows, cols, data} map.
cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) bad(path, key, "missing");
  if (!n.isMap()) bad(path, key, "expected a matrix {rows, cols, data}");
  const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
  if (!rows.isInt() || !cols.isInt()) bad(path, key, "rows and cols must be integers");
  if (!data.isSeq()) bad(path, key + ".data", "expected a list of numbers");
  const int r = int(rows), c = int(cols);
  if (r <= 0 || c <= 0 || int(data.size()) != r * c)
    bad(path, key,
        "data has " + std::to_string(data.size()) + " values, rows x cols = " + std::to_string(r) + " x " +
            std::to_string(c));
  cv::Mat m(r, c, CV_64F);
  for (int i = 0; i < r * c; ++i) {
    const cv::FileNode v = data[i];
    if (!v.isReal() && !v.isInt())
      bad(path, key + ".data", "value " + std::to_string(i) + " is not a number");
    m.at<double>(i / c, i % c) = double(v);
  }
  return m;
}

int read_positive_int(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) bad(path, key, "missing");
  if (!n.isInt()) bad(path, key, "expected an integer");
  const int v = int(n);
  if (v <= 0) bad(path, key, "must be > 0");
  return v;
}

}  // namespace

CameraIntrinsics CameraIntrinsics::load(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot open");
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  // ROS camera_calibration writes plain YAML; OpenCV's parser wants its directive first.
  if (text.rfind("%YAML", 0) != 0) text = "%YAML:1.0\n" + text;
  cv::FileStorage fs;
  try {
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML))
      throw std::runtime_error(path + ": not a valid YAML file");
  } catch (const cv::Exception& e) {
    // OpenCV puts the parser's "(line): reason" where the function name usually goes.
    std::string why = e.func.empty() ? e.err : e.func;
    if (const size_t close = why.find("): "); why.rfind('(', 0) == 0 && close != std::string::npos)
      why = "line " + why.substr(1, close - 1) + why.substr(close + 1);
    throw std::runtime_error(path + ": not a valid YAML file: " + why);
  }
  CameraIntrinsics in;
  in.width = read_positive_int(fs, path, "image_width");
  in.height = read_positive_int(fs, path, "image_height");
  const cv::Mat K = read_matrix(fs, path, "camera_matrix");
  if (K.rows != 3 || K.cols != 3) bad(path, "camera_matrix", "must be 3 x 3");
  for (int i = 0; i < 9; ++i) in.K.val[i] = K.at<double>(i / 3, i % 3);
  if (!(in.K(0, 0) > 0) || !(in.K(1, 1) > 0)) bad(path, "camera_matrix", "fx and fy must be > 0");
  if (in.K(2, 0) != 0 || in.K(2, 1) != 0 || in.K(2, 2) != 1)
    bad(path, "camera_matrix", "last row must be [0, 0, 1]");

  const cv::FileNode model = fs["distortion_model"];
  if (model.empty() || model.isNone()) bad(path, "distortion_model", "missing");
  if (!model.isString() || std::string(model) != "plumb_bob")
    bad(path, "distortion_model", "only plumb_bob (k1 k2 p1 p2 k3) is supported");
  const cv::Mat D = read_matrix(fs, path, "distortion_coefficients");
  if (D.total() != 5 && D.total() != 4)
    bad(path, "distortion_coefficients", "plumb_bob needs 5 values (k1 k2 p1 p2 k3)");
  in.dist.assign(5, 0.0);
  for (size_t i = 0; i < D.total(); ++i) in.dist[i] = D.at<double>(int(i / D.cols), int(i % D.cols));
  return in;
}

struct CameraModel::NoiseTiles {
  double sigma;
  std::array<cv::Mat, kNoiseTiles> pos, neg;  // |noise| where noise > 0 and < 0 (CV_8UC1)
};

CameraModel::CameraModel(const CameraIntrinsics& in, const DockGeometry& geom, uint64_t seed)
    : in_(in), geom_(geom), seed_(seed) {
  if (in_.width <= 0 || in_.height <= 0) throw std::invalid_argument("CameraModel: bad image size");
  if (in_.dist.size() < 5) in_.dist.resize(5, 0.0);
  // Beyond the image, k1 < 0 folds the distortion back; keep the radial factor monotonic
  // so points far outside the view never project into it.
  {
    const double cx = in_.K(0, 2), cy = in_.K(1, 2);
    const double xu = std::max(cx, in_.width - cx) / in_.K(0, 0);
    const double yu = std::max(cy, in_.height - cy) / in_.K(1, 1);
    const double r_img = std::hypot(xu, yu);
    const double k1 = in_.dist[0], k2 = in_.dist[1], k3 = in_.dist[4];
    r2_max_ = std::pow(3 * r_img, 2);
    for (double r = r_img; r < 3 * r_img; r += 0.01) {
      const double r2 = r * r;
      const double slope = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2;
      if (slope < 0.2) {
        r2_max_ = r2;
        break;
      }
    }
  }

  // Background grid: unit rays through the centres of the 1/8-resolution pixels, as
  // cv::resize (INTER_LINEAR) places them over the full frame.
  lo_w_ = (in_.width + kLoFactor - 1) / kLoFactor;
  lo_h_ = (in_.height + kLoFactor - 1) / kLoFactor;
  std::vector<cv::Point2d> pts;
  pts.reserve(size_t(lo_w_) * lo_h_);
  for (int j = 0; j < lo_h_; ++j)
    for (int i = 0; i < lo_w_; ++i)
      pts.emplace_back((i + 0.5) * in_.width / lo_w_ - 0.5, (j + 0.5) * in_.height / lo_h_ - 0.5);
  std::vector<cv::Point2d> norm;
  cv::undistortPoints(pts, norm, cv::Mat(in_.K), in_.dist);
  lo_rays_.create(lo_h_, lo_w_, CV_32FC3);
  for (int j = 0; j < lo_h_; ++j)
    for (int i = 0; i < lo_w_; ++i) {
      const cv::Point2d& n = norm[size_t(j) * lo_w_ + i];
      const Eigen::Vector3d d = Eigen::Vector3d(n.x, n.y, 1).normalized();
      lo_rays_.at<cv::Vec3f>(j, i) = cv::Vec3f(float(d.x()), float(d.y()), float(d.z()));
    }

  // Marker textures: the white plate (8 cells) with the black pattern (6 cells incl. its
  // border) in its middle, in mip levels down to 16 px, so warping never aliases badly.
  const auto dict = cv::aruco::getPredefinedDictionary(geom_.aruco_dictionary);
  const int cell = kTexBase / 8;
  for (int m = 0; m < 4; ++m) {
    cv::Mat base(kTexBase, kTexBase, CV_8UC1, cv::Scalar(255));
    cv::Mat pattern;
    cv::aruco::drawMarker(dict, geom_.marker_ids[m], 6 * cell, pattern, 1);
    pattern.copyTo(base(cv::Rect(cell, cell, 6 * cell, 6 * cell)));
    marker_tex_[m].push_back(base);
    for (int s = kTexBase / 2; s >= 16; s /= 2) {
      cv::Mat lvl;
      cv::resize(base, lvl, cv::Size(s, s), 0, 0, cv::INTER_AREA);
      marker_tex_[m].push_back(lvl);
    }
  }
  for (int s = kTexBase; s >= 16; s /= 2) plate_alpha_.emplace_back(s, s, CV_8UC1, cv::Scalar(255));
  noise_tiles(CameraEnv{}.noise);  // the usual tiles now, not in the first frame
}

CameraModel::~CameraModel() = default;

bool CameraModel::project(const Eigen::Vector3d& p, cv::Point2d& px) const {
  if (!(p.z() > 1e-9)) return false;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const double k1 = in_.dist[0], k2 = in_.dist[1], p1 = in_.dist[2], p2 = in_.dist[3], k3 = in_.dist[4];
  const double rr = std::min(r2, r2_max_);
  const double radial = 1 + k1 * rr + k2 * rr * rr + k3 * rr * rr * rr;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  px.x = in_.K(0, 0) * xd + in_.K(0, 1) * yd + in_.K(0, 2);
  px.y = in_.K(1, 1) * yd + in_.K(1, 2);
  return true;
}

std::vector<cv::Point2d> CameraModel::marker_corners(const CameraScene& s, int m) const {
  if (m < 0 || m > 3) return {};
  const Eigen::Vector3d n = s.T_cam_comp.linear() * geom_.marker_normal(m);
  const Eigen::Vector3d c =
      s.T_cam_comp * (geom_.marker_normal(m) * geom_.marker_standoff + Eigen::Vector3d(0, 0, geom_.marker_z));
  if (n.dot(c) >= 0) return {};  // faces away
  std::vector<cv::Point2d> px(4);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = s.T_cam_comp * geom_.marker_corner(m, k);
    if (p.z() < kNear || !project(p, px[k])) return {};
    if (px[k].x < -0.5 || px[k].y < -0.5 || px[k].x > in_.width - 0.5 || px[k].y > in_.height - 0.5)
      return {};
  }
  return px;
}

std::shared_ptr<const CameraModel::NoiseTiles> CameraModel::noise_tiles(double sigma) const {
  std::lock_guard<std::mutex> lock(noise_mutex_);
  if (noise_ && std::abs(noise_->sigma - sigma) < 1e-3) return noise_;
  auto t = std::make_shared<NoiseTiles>();
  t->sigma = sigma;
  cv::Mat n(kNoiseTile, kNoiseTile, CV_32F);
  for (int k = 0; k < kNoiseTiles; ++k) {
    cv::RNG rng(seed_ * 0x9E3779B97F4A7C15ull + 0x5eed + k);
    rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
    cv::Mat pos = cv::max(n, 0.0), neg = cv::max(-n, 0.0);
    pos.convertTo(t->pos[k], CV_8U);
    neg.convertTo(t->neg[k], CV_8U);
  }
  noise_ = t;
  return noise_;
}

// The frame's light, exposure and heading: the brightness model of camera_model.hpp.
struct CameraModel::Optics {
  Optics(const CameraScene& s, double focal)
      : env(s.env),
        c(std::max(0.0, env.attenuation)),
        ambient(std::max(0.0, env.ambient)),
        led(std::max(0.0, env.led_intensity)),
        gain_lin(std::pow(10.0, env.gain_db / 20.0)),
        gain(255.0 * exposure(env) / 0.01 * gain_lin),
        depth(std::max(0.0, s.camera_depth)),
        fx(focal),
        up(s.up_cam.norm() > 1e-9 ? s.up_cam.normalized() : Eigen::Vector3d(0, -1, 0)),
        veil(0.6 * std::max(0.0, env.backscatter)),
        kd(0.25 * c + 0.02),
        slope(0.7 / (1 + 0.5 * c)) {
    fwd = Eigen::Vector3d::UnitZ() - up * up.z();
    fwd = fwd.norm() > 1e-6 ? fwd.normalized() : any_perpendicular(up);
    right = fwd.cross(up);
  }
  // The exposure [s]: as set, or the auto exposure's (the horizontal water at ae_target).
  static double exposure(const CameraEnv& e) {
    if (!e.auto_exposure) return std::max(0.0, e.exposure_s);
    const double water = std::max(1e-3, std::max(0.0, e.ambient) * 0.8 + 0.6 * std::max(0.0, e.backscatter));
    const double gain_lin = std::pow(10.0, e.gain_db / 20.0);
    return std::clamp(0.01 * e.ae_target / (water * gain_lin), e.ae_min_s, e.ae_max_s);
  }
  const CameraEnv& env;
  const double c;         // beam attenuation [1/m]
  const double ambient, led;
  const double gain_lin;  // gain_db as a factor
  const double gain;      // DN per relative unit
  const double depth;     // [m] of the camera
  const double fx;        // [px]
  const Eigen::Vector3d up;
  const double veil;      // backscatter's share of the water colour
  const double kd;        // diffuse attenuation of daylight [1/m]
  // Scattering makes the light field more diffuse: a weaker up/down gradient.
  const double slope;
  Eigen::Vector3d fwd, right;  // the camera's heading: forward and right in the horizontal plane

  // Daylight at a point of the camera frame (deeper = darker).
  double daylight(const Eigen::Vector3d& p) const {
    return ambient * std::exp(std::clamp(kd * p.dot(up), -50.0, std::log(3.0)));
  }
  // Light scattered into a ray by the water in front of an object (its veiling colour).
  Rgb water_path(double su) const { return kWater * (ambient * std::max(0.1, 0.8 + slope * su) + veil); }
  // What the camera sees of an object of radiance L at p: contrast falls to the water.
  Rgb seen(const Rgb& L, const Eigen::Vector3d& p) const {
    const double d = p.norm();
    const double t = std::exp(-c * d);
    return (L * t + water_path(p.normalized().dot(up)) * (1 - t)) * gain;
  }
  // Forward-scattering blur of an object d metres away [px].
  double blur_px(double d) const { return fx * std::max(0.0, env.forward_scatter) * c * d; }
};

namespace {

// Forward-scattering blur. Wide kernels as three box filters (cost independent of size).
void soften(cv::Mat& m, double sigma) {
  if (sigma < 0.5) return;
  if (sigma < 3) {
    cv::GaussianBlur(m, m, cv::Size(0, 0), sigma);
    return;
  }
  const int w = int(std::lround(std::sqrt(4 * sigma * sigma + 1))) | 1;  // 3 passes: var = (w² - 1) / 4
  for (int i = 0; i < 3; ++i) cv::blur(m, m, cv::Size(w, w), cv::Point(-1, -1), cv::BORDER_CONSTANT);
}

}  // namespace

// The frame being drawn and the primitives objects are drawn with. Each builds its
// coverage maps only over its ROI.
struct CameraModel::Canvas {
  const CameraModel& cam;
  const Optics& op;
  Target tgt;
  cv::Rect image;

  bool to_px(const Eigen::Vector3d& p, cv::Point2f& q) const {
    const int W = image.width, H = image.height;
    cv::Point2d d;
    if (p.z() < kNear || !cam.project(p, d)) return false;
    q = cv::Point2f(float(std::clamp(d.x, -4.0 * W, 5.0 * W)), float(std::clamp(d.y, -4.0 * H, 5.0 * H)));
    return true;
  }
  // A solid cylinder from a to b (camera frame) of radius rad, flat colour L, opacity op.
  void cylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double rad, const Rgb& L, double opacity) {
    const Eigen::Vector3d ax = (b - a).normalized();
    const Eigen::Vector3d e1 = any_perpendicular(ax), e2 = ax.cross(e1);
    std::vector<cv::Point2f> pts;
    for (const Eigen::Vector3d& end : {a, b})
      for (int k = 0; k < 24; ++k) {
        const double th = k * 2 * std::numbers::pi / 24;
        cv::Point2f q;
        if (!to_px(end + rad * (std::cos(th) * e1 + std::sin(th) * e2), q)) return;
        pts.push_back(q);
      }
    const Eigen::Vector3d mid = (a + b) / 2;
    const double sig = op.blur_px(mid.norm());
    const int pad = int(std::ceil(3 * sig)) + 2;
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    const cv::Rect r = (cv::boundingRect(hull) + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & image;
    if (r.empty()) return;
    cv::Mat alpha(r.size(), CV_8UC1, cv::Scalar(0));
    std::vector<cv::Point> poly;
    for (const auto& q : hull)
      poly.emplace_back(int(std::lround((q.x - r.x) * 16)), int(std::lround((q.y - r.y) * 16)));
    cv::fillConvexPoly(alpha, poly, cv::Scalar(255 * std::clamp(opacity, 0.0, 1.0)), cv::LINE_AA, 4);
    soften(alpha, sig);
    const Rgb col = op.seen(L, mid);
    blend(tgt, r, alpha, nullptr, col, col);
  }
  // Separable Gaussian light of peak A (DN) and sigma sg (px) at q, colour col.
  void glow(const cv::Point2f& q, double A, double sg, const Rgb& col) {
    if (A * op.gain <= 0.5 || sg <= 0) return;
    const double rad = sg * std::sqrt(2 * std::log(A * op.gain / 0.5));
    const cv::Rect r =
        cv::Rect(int(std::floor(q.x - rad)), int(std::floor(q.y - rad)), int(2 * rad + 2), int(2 * rad + 2)) &
        image;
    if (r.empty()) return;
    add_glow(tgt, r, gauss(r.width, r.x, q.x, sg), gauss(r.height, r.y, q.y, sg), col * (A * op.gain));
  }
};

// Objects with their distance from the camera, drawn far to near (painter's algorithm).
struct CameraModel::DrawList {
  std::vector<std::pair<double, std::function<void()>>> items;
  void add(double distance, std::function<void()> draw) { items.emplace_back(distance, std::move(draw)); }
  void draw_far_to_near() {
    std::stable_sort(items.begin(), items.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (auto& it : items) it.second();
  }
};

void CameraModel::render(const CameraScene& s, uint64_t frame, cv::Mat& out, bool bayer) const {
  const int W = in_.width, H = in_.height;
  if (bayer && ((W | H) & 1))
    throw std::invalid_argument("CameraModel::render: Bayer needs an even image size");
  const Optics op(s, in_.K(0, 0));
  draw_water(op, out, bayer);
  Canvas canvas{*this, op, Target{out, bayer}, cv::Rect(0, 0, W, H)};
  DrawList objects;
  queue_sun_glints(frame, op, canvas, objects);
  queue_floaters(s, op, canvas, objects);
  queue_buoy(s, op, canvas, objects);
  queue_component(s, op, canvas, objects);
  queue_led_halo(s, op, canvas, objects);
  objects.draw_far_to_near();
  add_sensor_noise(op, frame, out);
}

// Water background on the coarse grid, upsampled with cv::resize to mono or the mosaic.
void CameraModel::draw_water(const Optics& op, cv::Mat& out, bool bayer) const {
  const int W = in_.width, H = in_.height;
  cv::Mat lo(lo_h_, lo_w_, bayer ? CV_8UC4 : CV_8UC1);
  const float ux = float(op.up.x()), uy = float(op.up.y()), uz = float(op.up.z());
  const float fdepth = float(op.depth), fc = float(op.c), fa = float(op.ambient), fveil = float(op.veil),
              fslope = float(op.slope);
  for (int j = 0; j < lo_h_; ++j) {
    const cv::Vec3f* r = lo_rays_.ptr<cv::Vec3f>(j);
    uint8_t* o = lo.ptr<uint8_t>(j);
    for (int i = 0; i < lo_w_; ++i) {
      const float su = r[i][0] * ux + r[i][1] * uy + r[i][2] * uz;
      const float w = fa * std::max(0.1f, 0.8f + fslope * su) + fveil;
      Rgb col = kWater * w;
      if (su > 0.02f) {  // the surface: Snell's window (bright sky) or internal reflection
        const float ts = std::exp(-fc * fdepth / su);
        const float snell = std::clamp((su - 0.62f) / 0.08f, 0.f, 1.f);
        col = col * (1 - ts) + kSurface * (fa * (1.2f + 1.8f * snell) * ts);
      }
      col = col * op.gain;
      if (bayer) {
        o[4 * i + 0] = cv::saturate_cast<uint8_t>(col[0]);
        o[4 * i + 1] = o[4 * i + 2] = cv::saturate_cast<uint8_t>(col[1]);
        o[4 * i + 3] = cv::saturate_cast<uint8_t>(col[2]);
      } else {
        o[i] = cv::saturate_cast<uint8_t>(luminance(col));
      }
    }
  }
  if (!bayer) {
    cv::resize(lo, out, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
  } else {
    // Half-resolution (R, G, G, B) pixels are the mosaic's 2x2 cells: (R, G) pairs are
    // the even rows, (G, B) pairs the odd rows.
    thread_local cv::Mat half;
    cv::resize(lo, half, cv::Size(W / 2, H / 2), 0, 0, cv::INTER_LINEAR);
    out.create(H, W, CV_8UC1);
    const cv::Mat src(H / 2, W / 2, CV_16UC2, half.data, half.step);
    cv::Mat dst[2] = {cv::Mat(H / 2, W / 2, CV_16UC1, out.data, out.step * 2),
                      cv::Mat(H / 2, W / 2, CV_16UC1, out.data + out.step, out.step * 2)};
    const int from_to[4] = {0, 0, 1, 1};
    cv::mixChannels(&src, 1, dst, 2, from_to, 2);
  }
}

// Sun glints: sunlight reflected by wave facets near the surface, fixed in directions
// relative to the camera's heading, wandering and flickering with the waves.
void CameraModel::queue_sun_glints(uint64_t frame, const Optics& op, Canvas& canvas, DrawList& objects) const {
  if (!(op.env.sun_glints > 0 && op.ambient > 0)) return;
  const double s_lo = std::max(0.05, op.depth / 10.0), s_hi = 0.7;
  for (int i = 0; i < op.env.sun_glints && s_lo < s_hi; ++i) {
    // Where a glint is comes from the seed, how it moves from the frame.
    auto base = Rng::keyed(seed_, 0x611A7, uint64_t(i));
    auto now = Rng::keyed(seed_ ^ 0x5EA5, frame, uint64_t(i));
    const double az = base.uniform(-0.8, 0.8) + now.uniform(-0.01, 0.01);
    const double su = std::clamp(base.uniform(s_lo, s_hi) + now.uniform(-0.005, 0.005), s_lo, s_hi);
    const double size = base.uniform(0.03, 0.08);  // [m] on the surface
    const double flicker = now.uniform(0.5, 1.0);
    const double cu = std::sqrt(1 - su * su);
    const Eigen::Vector3d ray = cu * (std::cos(az) * op.fwd + std::sin(az) * op.right) + su * op.up;
    const Eigen::Vector3d p = ray * (op.depth / su);
    cv::Point2f q;
    if (!canvas.to_px(p, q)) continue;
    const double d = p.norm();
    // On the surface: behind everything under it, floaters included.
    objects.add(1e6 + d, [&op, &canvas, p, q, d, size, flicker] {
      const double sg = std::hypot(op.fx * size / p.z(), op.blur_px(d));
      canvas.glow(q, 6.0 * op.ambient * flicker * std::exp(-op.c * d), sg, kLed);
    });
  }
}

// Floaters of the surface platform.
void CameraModel::queue_floaters(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const {
  const Eigen::Vector3d floater_axis = s.floater_axis_cam.norm() > 1e-9 ? s.floater_axis_cam.normalized() : op.right;
  for (const Eigen::Vector3d& f : s.floaters) {
    const Eigen::Vector3d ax = floater_axis;
    objects.add(f.norm(), [this, &s, &op, &canvas, f, ax] {
      const DockGeometry& g = geom_;
      const double su = f.normalized().dot(op.up);  // looking up sees the shaded underside
      const double L = std::clamp(s.floater_albedo, 0.0, 1.0) * op.daylight(f) * (0.2 + std::max(0.0, 0.5 - su));
      canvas.cylinder(f - ax * (g.platform_length / 2), f + ax * (g.platform_length / 2), g.floater_diameter / 2,
                      kWhite * L, 1.0);
    });
  }
}

// The white buoy above the component, lit from above.
void CameraModel::queue_buoy(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const {
  const Eigen::Vector3d b = s.T_cam_comp * Eigen::Vector3d(0, 0, geom_.buoy_z);
  objects.add(b.norm(), [this, &op, &canvas, b] { draw_buoy(b, op, canvas); });
}

void CameraModel::draw_buoy(const Eigen::Vector3d& b, const Optics& op, Canvas& canvas) const {
  const Eigen::Vector3d& up = op.up;
  cv::Point2f q;
  if (!canvas.to_px(b, q)) return;
  const double R = op.fx * (geom_.buoy_diameter / 2) / b.z();
  const double sig = op.blur_px(b.norm());
  const double ext = R + 3 * sig + 2;
  const cv::Rect r =
      cv::Rect(int(std::floor(q.x - ext)), int(std::floor(q.y - ext)), int(2 * ext + 2), int(2 * ext + 2)) &
      canvas.image;
  if (r.empty()) return;
  cv::Mat alpha(r.size(), CV_8UC1), shade(r.size(), CV_8UC1);
  for (int y = 0; y < r.height; ++y) {
    uint8_t* a = alpha.ptr<uint8_t>(y);
    uint8_t* sh = shade.ptr<uint8_t>(y);
    for (int x = 0; x < r.width; ++x) {
      const double nx = (r.x + x - q.x) / R, ny = (r.y + y - q.y) / R;
      const double rr = nx * nx + ny * ny;
      const double cov = std::clamp(R * (1 - std::sqrt(rr)) + 0.5, 0.0, 1.0);
      const double nz = -std::sqrt(std::max(0.0, 1 - rr));
      const double lit = std::max(0.0, nx * up.x() + ny * up.y() + nz * up.z());
      a[x] = uint8_t(255 * cov + 0.5);
      sh[x] = uint8_t(255 * cov * lit + 0.5);
    }
  }
  soften(alpha, sig);
  soften(shade, sig);
  const double E = op.daylight(b);
  // Diffuse light all round, and the downwelling light on its top.
  blend(canvas.tgt, r, alpha, &shade, op.seen(kWhite * (1.0 * E), b), op.seen(kWhite * (3.5 * E), b));
}

// The docking component: LED-lit clear enclosure, electromagnet, backlit markers.
void CameraModel::queue_component(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const {
  objects.add(s.T_cam_comp.translation().norm(), [this, &s, &op, &canvas] { draw_component(s, op, canvas); });
}

void CameraModel::draw_component(const CameraScene& s, const Optics& op, Canvas& canvas) const {
  const Eigen::Isometry3d& T = s.T_cam_comp;
  const DockGeometry& g = geom_;
  const Eigen::Vector3d o = T.translation();
  const double E = op.daylight(o);
  const double h = g.enclosure_height / 2;
  canvas.cylinder(T * Eigen::Vector3d(0, 0, -h), T * Eigen::Vector3d(0, 0, h), g.enclosure_diameter / 2,
                  kLed * (1.4 * op.led) + kWhite * (0.3 * E), std::min(0.9, 0.3 + 0.6 * op.led));
  if (g.magnet_z > h)
    canvas.cylinder(T * Eigen::Vector3d(0, 0, h), T * Eigen::Vector3d(0, 0, g.magnet_z), 0.05, kWhite * (0.08 * E),
                    1.0);
  for (int m = 0; m < 4; ++m) draw_marker(s, m, E, op, canvas);
}

// Marker m's plate: its texture at the mip level nearest its size, warped into place.
void CameraModel::draw_marker(const CameraScene& s, int m, double E, const Optics& op, Canvas& canvas) const {
  const Eigen::Isometry3d& T = s.T_cam_comp;
  const DockGeometry& g = geom_;
  const double plate_scale = g.plate_size / g.marker_size;
  const Eigen::Vector3d n = T.linear() * g.marker_normal(m);
  const Eigen::Vector3d mc = T * (g.marker_normal(m) * g.marker_standoff + Eigen::Vector3d(0, 0, g.marker_z));
  if (n.dot(mc) >= 0) return;  // faces away
  std::vector<cv::Point2f> dst(4);
  bool ok = true;
  for (int k = 0; k < 4; ++k) ok = ok && canvas.to_px(T * g.marker_corner(m, k), dst[k]);
  if (!ok) return;
  double side = 0;
  for (int k = 0; k < 4; ++k) side = std::max(side, double(cv::norm(dst[k] - dst[(k + 1) % 4])));
  side *= plate_scale;
  size_t lvl = 0;
  while (lvl + 1 < plate_alpha_.size() && plate_alpha_[lvl + 1].cols >= side) ++lvl;
  const int S = plate_alpha_[lvl].cols;
  const float a = S / 8.f - 0.5f, b = 7 * S / 8.f - 0.5f;  // pattern corners in the texture
  const std::vector<cv::Point2f> src{{a, a}, {b, a}, {b, b}, {a, b}};
  const cv::Matx33d Hm = cv::getPerspectiveTransform(src, dst);
  std::vector<cv::Point2f> plate;
  const float e0 = -0.5f, e1 = S - 0.5f;
  cv::perspectiveTransform(std::vector<cv::Point2f>{{e0, e0}, {e1, e0}, {e1, e1}, {e0, e1}}, plate, Hm);
  const double sig = op.blur_px(mc.norm());
  const int pad = int(std::ceil(3 * sig)) + 2;
  const cv::Rect r = (cv::boundingRect(plate) + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & canvas.image;
  if (r.empty()) return;
  const cv::Matx33d M = cv::Matx33d(1, 0, -r.x, 0, 1, -r.y, 0, 0, 1) * Hm;
  cv::Mat alpha, tex;
  cv::warpPerspective(plate_alpha_[lvl], alpha, M, r.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  cv::warpPerspective(marker_tex_[m][lvl], tex, M, r.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  soften(alpha, sig);
  soften(tex, sig);
  // Backlight through the white ABS plus daylight on it; the black print blocks both.
  const Rgb white = kWhite * (0.6 * op.led + 0.8 * E), black = kWhite * (0.04 * E + 0.01 * op.led);
  blend(canvas.tgt, r, alpha, &tex, op.seen(black, mc), op.seen(white, mc));
}

// LED halo: the LEDs' light scattered (mostly more than once) by the water between; a
// phenomenological glow that is faint in clear water, grows wider with the optical depth
// c·d and outlives the direct image, as it is lost to absorption (~0.3 c) rather than c.
void CameraModel::queue_led_halo(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const {
  if (!(op.led > 0)) return;
  const Eigen::Vector3d led_p = s.T_cam_comp * Eigen::Vector3d(0, 0, geom_.led_z);
  objects.add(led_p.norm() - 1e-3, [this, &op, &canvas, led_p] {
    cv::Point2f q;
    if (!canvas.to_px(led_p, q)) return;
    const double d = led_p.norm(), cd = op.c * d;
    const double spread = 1 + 0.5 * cd;
    const double A = op.led * std::max(0.0, op.env.halo) * 6.0 * std::pow(1 - std::exp(-0.5 * cd), 2) * std::exp(-0.3 * cd) / spread;
    const double sg = std::hypot(op.fx * 2 * geom_.led_radius * spread / led_p.z(), op.blur_px(d));
    canvas.glow(q, A, sg, kLed);
  });
}

// Sensor noise: per 512 px block a random window of one of the precomputed tiles;
// adding |n| where n > 0 then subtracting |n| where n < 0 is exact with saturation.
void CameraModel::add_sensor_noise(const Optics& op, uint64_t frame, cv::Mat& out) const {
  const int W = in_.width, H = in_.height;
  const double sigma = std::max(0.0, op.env.noise) * op.gain_lin;
  if (!(sigma > 0.05)) return;
  const auto tiles = noise_tiles(sigma);
  auto rng = Rng::keyed(seed_, frame, 0x4015E);
  for (int y = 0; y < H; y += kNoiseBlock)
    for (int x = 0; x < W; x += kNoiseBlock) {
      const int bw = std::min(kNoiseBlock, W - x), bh = std::min(kNoiseBlock, H - y);
      const int k = int(rng.below(kNoiseTiles));
      const cv::Rect win(int(rng.below(kNoiseTile - bw + 1)), int(rng.below(kNoiseTile - bh + 1)), bw, bh);
      cv::Mat blk = out(cv::Rect(x, y, bw, bh));
      cv::add(blk, tiles->pos[k](win), blk);
      cv::subtract(blk, tiles->neg[k](win), blk);
    }
}

}  // namespace dockline::sim
