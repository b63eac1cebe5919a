#include "dockline/foxglove/images.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

namespace dockline::foxglove {

namespace {

constexpr const char* kTimeIdl = R"(module foxglove {
struct Time {
  uint32 sec;
  uint32 nsec;
};
};
)";

// XCDR1, little-endian, @final structs: members aligned to their size (8 at most),
// counted from the end of the encapsulation header.
class CdrOut {
 public:
  CdrOut() { b_ = {0x00, 0x01, 0x00, 0x00}; }
  void align(std::size_t n) {
    while ((b_.size() - 4) % n) b_.push_back(0);
  }
  void u32(uint32_t v) { put(&v, 4); }
  void f64(double v) { put(&v, 8); }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  void bytes(std::span<const uint8_t> d) {
    u32(static_cast<uint32_t>(d.size()));
    b_.insert(b_.end(), d.begin(), d.end());
  }
  void time(int64_t ns) {
    if (ns < 0) ns = 0;
    u32(static_cast<uint32_t>(ns / 1000000000));
    u32(static_cast<uint32_t>(ns % 1000000000));
  }
  void reserve(std::size_t n) { b_.reserve(n); }
  std::vector<uint8_t> take() { return std::move(b_); }

 private:
  template <typename T>
  void put(const T* v, std::size_t n) {
    align(n);
    auto* p = reinterpret_cast<const uint8_t*>(v);
    b_.insert(b_.end(), p, p + n);  // little-endian hosts only (x86-64, aarch64)
  }
  std::vector<uint8_t> b_;
};

}  // namespace

const std::string& raw_image_idl() {
  static const std::string s = std::string(kTimeIdl) + R"(module foxglove {
struct RawImage {
  Time timestamp;
  string frame_id;
  uint32 width;
  uint32 height;
  string encoding;
  uint32 step;
  sequence<uint8> data;
};
};
)";
  return s;
}

const std::string& frame_transform_idl() {
  static const std::string s = std::string(kTimeIdl) + R"(module foxglove {
struct Vector3 {
  double x;
  double y;
  double z;
};
struct Quaternion {
  double x;
  double y;
  double z;
  double w;
};
struct FrameTransform {
  Time timestamp;
  string parent_frame_id;
  string child_frame_id;
  Vector3 translation;
  Quaternion rotation;
};
};
)";
  return s;
}

std::vector<uint8_t> encode(const RawImage& m) {
  if (m.data.size() < static_cast<std::size_t>(m.height) * m.step)
    throw std::invalid_argument("foxglove::RawImage: " + std::to_string(m.data.size()) + " data bytes for " +
                                std::to_string(m.height) + " rows of " + std::to_string(m.step));
  CdrOut o;
  o.reserve(m.data.size() + m.frame_id.size() + m.encoding.size() + 64);
  o.time(m.stamp_ns);
  o.str(m.frame_id);
  o.u32(m.width);
  o.u32(m.height);
  o.str(m.encoding);
  o.u32(m.step);
  o.bytes(m.data.first(static_cast<std::size_t>(m.height) * m.step));
  return o.take();
}

std::vector<uint8_t> encode(const FrameTransform& m) {
  CdrOut o;
  o.time(m.stamp_ns);
  o.str(m.parent_frame_id);
  o.str(m.child_frame_id);
  for (double v : m.translation) o.f64(v);
  for (double v : m.rotation) o.f64(v);
  return o.take();
}

void quaternion_from_rpy(double roll, double pitch, double yaw, double q[4]) {
  // q = qz(yaw) * qy(pitch) * qx(roll)
  double cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  q[0] = sr * cp * cy - cr * sp * sy;
  q[1] = cr * sp * cy + sr * cp * sy;
  q[2] = cr * cp * sy - sr * sp * cy;
  q[3] = cr * cp * cy + sr * sp * sy;
}

bool FanRenderer::rebuild(std::span<const float> az, std::span<const float> rg, std::string& why) {
  const std::size_t nb = az.size(), nr = rg.size();
  for (std::size_t i = 0; i < nb; ++i)
    if (!std::isfinite(az[i]) || std::fabs(az[i]) >= static_cast<float>(M_PI)) {
      why = "beam azimuth " + std::to_string(i) + " is not in (-pi, pi)";
      return false;
    }
  for (std::size_t i = 0; i < nr; ++i)
    if (!std::isfinite(rg[i]) || rg[i] < 0 || (i > 0 && rg[i] <= rg[i - 1])) {
      why = "ranges are not finite, non-negative and increasing (bin " + std::to_string(i) + ")";
      return false;
    }
  // Beams sorted by azimuth; each covers half the way to its neighbours.
  std::vector<std::size_t> order(nb);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return az[a] < az[b]; });
  std::vector<float> sorted(nb);
  for (std::size_t i = 0; i < nb; ++i) sorted[i] = az[order[i]];
  const float half_beam = nb > 1 ? (sorted.back() - sorted.front()) / static_cast<float>(2 * (nb - 1)) : 0.01f;
  const float dr = nr > 1 ? (rg.back() - rg.front()) / static_cast<float>(nr - 1) : 0.01f;
  const double amin = sorted.front() - half_beam, amax = sorted.back() + half_beam;
  const double rmax = rg.back() + dr / 2, rmin = std::max(0.0f, rg.front() - dr / 2);
  const double scale = height_ / rmax;  // px per m
  const double half_width_m = rmax * std::max(std::fabs(std::sin(std::clamp(amin, -M_PI / 2, M_PI / 2))),
                                              std::fabs(std::sin(std::clamp(amax, -M_PI / 2, M_PI / 2))));
  width_ = std::max<uint32_t>(2, 2 * static_cast<uint32_t>(std::ceil(half_width_m * scale)));
  lut_.assign(static_cast<std::size_t>(width_) * height_, -1);
  for (uint32_t v = 0; v < height_; ++v) {
    const double fwd = (height_ - 0.5 - v) / scale;
    for (uint32_t u = 0; u < width_; ++u) {
      const double stb = (u + 0.5 - width_ / 2.0) / scale;
      const double r = std::hypot(fwd, stb), a = std::atan2(stb, fwd);
      if (r < rmin || r > rmax || a < amin || a > amax) continue;
      auto bi = std::lower_bound(sorted.begin(), sorted.end(), static_cast<float>(a)) - sorted.begin();
      if (bi == static_cast<long>(nb) || (bi > 0 && a - sorted[bi - 1] < sorted[bi] - a)) --bi;
      auto ri = std::lower_bound(rg.begin(), rg.end(), static_cast<float>(r)) - rg.begin();
      if (ri == static_cast<long>(nr) || (ri > 0 && r - rg[ri - 1] < rg[ri] - r)) --ri;
      lut_[static_cast<std::size_t>(v) * width_ + u] = static_cast<int32_t>(ri * nb + order[bi]);
    }
  }
  az_.assign(az.begin(), az.end());
  rg_.assign(rg.begin(), rg.end());
  return true;
}

bool FanRenderer::render(std::span<const float> az, std::span<const float> rg, std::span<const uint8_t> data,
                         SampleType type, std::string& why) {
  const std::size_t size = type == SampleType::U8 ? 1 : type == SampleType::U16 ? 2 : 4;
  if (az.empty() || rg.empty()) {
    why = "no beams or no range bins";
    return false;
  }
  if (data.size() != az.size() * rg.size() * size) {
    why = std::to_string(data.size()) + " data bytes for " + std::to_string(rg.size()) + " bins x " +
          std::to_string(az.size()) + " beams of " + std::to_string(size) + " bytes";
    return false;
  }
  if (!std::equal(az.begin(), az.end(), az_.begin(), az_.end()) || !std::equal(rg.begin(), rg.end(), rg_.begin(), rg_.end())) {
    az_.clear();
    rg_.clear();
    if (!rebuild(az, rg, why)) return false;
  }
  const std::size_t n = az.size() * rg.size();
  std::vector<uint8_t> v8(n);
  if (type == SampleType::U8) {
    std::memcpy(v8.data(), data.data(), n);
  } else {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      const uint8_t* p = data.data() + i * size;
      if (type == SampleType::U16) v[i] = static_cast<uint16_t>(p[0] | p[1] << 8);
      else if (type == SampleType::U32) v[i] = static_cast<uint32_t>(p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24);
      else {
        float f;
        std::memcpy(&f, p, 4);
        v[i] = std::isfinite(f) && f > 0 ? f : 0.0;
      }
    }
    double mx = *std::max_element(v.begin(), v.end());
    for (std::size_t i = 0; i < n; ++i) v8[i] = mx > 0 ? static_cast<uint8_t>(std::lround(255.0 * v[i] / mx)) : 0;
  }
  pixels_.assign(lut_.size(), 0);
  for (std::size_t i = 0; i < lut_.size(); ++i)
    if (lut_[i] >= 0) pixels_[i] = v8[static_cast<std::size_t>(lut_[i])];
  return true;
}

}  // namespace dockline::foxglove
