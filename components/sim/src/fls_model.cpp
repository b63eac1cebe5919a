#include "dockline/sim/fls_model.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "dockline/base/rng.hpp"

namespace dockline::sim {
namespace {

constexpr int kGaussStep = 64;       // samples per σ of the Gaussian table
constexpr int kGaussSpan = 4;        // table covers 0..4 σ
constexpr int kBvSamples = 1024;
constexpr int kExpBits = 12;         // Exp(1) quantile table of 2^12 entries
constexpr int kLutShift = 15;        // pixel LUT index: float bits >> 15 (8 mantissa bits)
constexpr float kRangeSigmaBins = 0.5f;
constexpr float kOcclusionTolerance = 0.01f;  // [m] a scatterer lying on a plane stays visible


// Salts keep the per-ping streams apart.
enum Salt : uint64_t { kPixels = 1, kEvents = 2, kStripes = 3 };


// Poisson count by summing Exp(1) arrival gaps: exact, and cheap for the rates used here.
int poisson(Rng& rng, double mean) {
  int n = 0;
  double t = 0;
  while (n < 1000000) {
    t -= std::log1p(-rng.uniform());
    if (t > mean) break;
    ++n;
  }
  return n;
}

// Vertical beam pattern (two-way power) of x = |φ| / (fov_v/2): a Gaussian main lobe, −3 dB
// at the edge of the nominal fan (x = 1), −12 dB at x = 2, cut at x = extent.
double vertical_pattern(double x, double extent) { return x > extent ? 0.0 : std::exp(-std::numbers::ln2 * x * x); }

class Checker {
 public:
  template <class T>
  void range(const char* field, T value, T lo, T hi, const char* expect) {
    if (!(value >= lo && value <= hi)) fail(field, value, expect);
  }
  template <class T>
  void positive(const char* field, T value) {
    if (!(value > 0) || !std::isfinite(static_cast<double>(value))) fail(field, value, "> 0");
  }
  template <class T>
  [[noreturn]] void fail(const char* field, T value, const char* expect) {
    std::ostringstream s;
    s << "FlsConfig." << field << " = " << value << " is invalid: expected " << expect;
    throw std::invalid_argument(s.str());
  }
};

void validate(const FlsConfig& c) {
  constexpr double pi = std::numbers::pi;
  Checker k;
  k.range("beams", c.beams, 1, 2048, "1..2048");
  k.range("bins", c.bins, 1, 4096, "1..4096");
  if (!(c.fov_h > 0 && c.fov_h < pi)) k.fail("fov_h", c.fov_h, "(0, pi) rad");
  if (!(c.fov_v > 0 && c.fov_v < pi)) k.fail("fov_v", c.fov_v, "(0, pi) rad");
  k.range("vertical_extent", c.vertical_extent, 1.0, 4.0, "1..4");
  k.positive("min_range", c.min_range);
  if (!(c.max_range > c.min_range && std::isfinite(c.max_range)))
    k.fail("max_range", c.max_range, "finite and > min_range");
  k.positive("sound_speed", c.sound_speed);
  k.range("gain_db", c.gain_db, -100.0, 100.0, "-100..100 dB");
  k.range("source_level", c.source_level, 0.0, 1e12, "0..1e12");
  k.range("echo_loss_db_per_m", c.echo_loss_db_per_m, 0.0, 10.0, "0..10 dB/m");
  k.range("noise", c.noise, 0.0, 1e6, "0..1e6");
  k.range("noise_growth_db_per_m", c.noise_growth_db_per_m, 0.0, 10.0, "0..10 dB/m");
  k.range("speckle", c.speckle, 0.0, 1.0, "0..1");
  k.range("stripe_count", c.stripe_count, 0, c.beams, "0..beams");
  k.range("stripe_strength", c.stripe_strength, 0.0, 1e6, "0..1e6");
  k.range("stripe_persistence_pings", c.stripe_persistence_pings, 1, 1 << 30, ">= 1");
  k.range("spikes_per_ping", c.spikes_per_ping, 0.0, 10000.0, "0..10000");
  k.range("spike_level", c.spike_level, 0.0, 1e6, "0..1e6");
  k.range("dvl_burst_probability", c.dvl_burst_probability, 0.0, 1.0, "0..1");
  k.range("dvl_burst_level", c.dvl_burst_level, 0.0, 1e6, "0..1e6");
  k.positive("dvl_burst_width", c.dvl_burst_width);
  k.range("beam_spread", c.beam_spread, 0.0, 16.0, "0..16 beam widths");
  if (!(c.display_gamma > 0 && c.display_gamma <= 2)) k.fail("display_gamma", c.display_gamma, "(0, 2]");
}

}  // namespace

// A plane with unit normal, the sonar on its water side at distance h0 = -d.
struct FlsModel::UnitPlane {
  float nx, ny, nz, d, h0, reflectivity;
};

FlsModel::FlsModel(const FlsConfig& cfg) : cfg_(cfg) {
  validate(cfg_);
  const int nb = cfg_.beams, nr = cfg_.bins;
  beam_width_ = cfg_.fov_h / nb;
  range_res_ = (cfg_.max_range - cfg_.min_range) / std::max(1, nr - 1);
  half_fov_v_ = std::min(0.49 * std::numbers::pi, cfg_.vertical_extent * cfg_.fov_v / 2);  // rendered extent
  sin_half_fov_v_ = std::sin(half_fov_v_);

  azimuths_.resize(nb);
  cos_az_.resize(nb);
  sin_az_.resize(nb);
  for (int j = 0; j < nb; ++j) {
    const double az = -cfg_.fov_h / 2 + (j + 0.5) * beam_width_;
    azimuths_[j] = static_cast<float>(az);
    cos_az_[j] = static_cast<float>(std::cos(az));
    sin_az_[j] = static_cast<float>(std::sin(az));
  }
  ranges_.resize(nr);
  echo_loss_.resize(nr);
  noise_floor_.resize(nr);
  stripe_ramp_.resize(nr);
  inv_range_.resize(nr);
  range_loss_.resize(nr);
  min_cos_graze_.resize(nr);
  for (int b = 0; b < nr; ++b) {
    const double r = cfg_.min_range + b * range_res_;
    const double frac = nr > 1 ? static_cast<double>(b) / (nr - 1) : 0.0;
    ranges_[b] = static_cast<float>(r);
    echo_loss_[b] = static_cast<float>(std::pow(10.0, -cfg_.echo_loss_db_per_m * r / 10));
    noise_floor_[b] = static_cast<float>(
        cfg_.noise * std::pow(10.0, cfg_.noise_growth_db_per_m * (r - cfg_.min_range) / 10));
    stripe_ramp_[b] = static_cast<float>(0.2 + 0.8 * frac);
    inv_range_[b] = static_cast<float>(1 / r);
    range_loss_[b] = static_cast<float>(r) * echo_loss_[b];
    // Near normal incidence a range step cuts a ring of radius sqrt(2 r dr) from the plane,
    // not a strip dr / cos(grazing) -> infinity long: each of the two branches is capped there.
    min_cos_graze_[b] = static_cast<float>(std::sqrt(range_res_ / (2 * r)));
  }

  gauss_.resize(kGaussSpan * kGaussStep + 1);
  for (size_t i = 0; i < gauss_.size(); ++i) {
    const double x = static_cast<double>(i) / kGaussStep;
    gauss_[i] = static_cast<float>(std::exp(-0.5 * x * x));
  }
  beam_taps_ = cfg_.beam_spread > 0 ? static_cast<int>(std::ceil(3 * cfg_.beam_spread)) : 0;
  beam_weight_sum_ = 0;
  for (int k = -beam_taps_; k <= beam_taps_; ++k)
    beam_weight_sum_ += beam_taps_ ? std::exp(-0.5 * k * k / (cfg_.beam_spread * cfg_.beam_spread)) : 1.0;

  bv_of_sin_.resize(kBvSamples + 1);
  for (int i = 0; i <= kBvSamples; ++i) {
    const double phi = std::asin(std::min(1.0, static_cast<double>(i) / kBvSamples * sin_half_fov_v_));
    bv_of_sin_[i] = static_cast<float>(vertical_pattern(phi / (cfg_.fov_v / 2), cfg_.vertical_extent));
  }

  exp_quantiles_.resize(1 << kExpBits);
  for (size_t i = 0; i < exp_quantiles_.size(); ++i)
    exp_quantiles_[i] = static_cast<float>(-std::log1p(-(i + 0.5) / exp_quantiles_.size()));

  // Pixel LUT over the float's bit pattern (monotone for floats >= 0); the upper half
  // (negative floats) maps to 0.
  lut_.assign(size_t{1} << (32 - kLutShift), 0);
  const double gain = std::pow(10.0, cfg_.gain_db / 10);
  for (uint32_t i = 0; i < (1u << (31 - kLutShift)); ++i) {
    const uint32_t bits = (i << kLutShift) | (1u << (kLutShift - 1));
    const float p = std::bit_cast<float>(bits);
    double v = 255;
    if (std::isfinite(p)) v = 255 * std::min(1.0, std::pow(gain * p, cfg_.display_gamma));
    lut_[i] = static_cast<uint8_t>(std::lround(v));
  }
}

double FlsModel::max_ping_rate() const { return cfg_.sound_speed / (2 * cfg_.max_range); }

int FlsModel::beam_of(double azimuth) const {
  const double u = (azimuth + cfg_.fov_h / 2) / beam_width_;
  if (!(u >= 0 && u <= cfg_.beams)) return -1;
  return std::min(cfg_.beams - 1, static_cast<int>(u));
}

int FlsModel::bin_of(double range) const {
  const double v = (range - cfg_.min_range) / range_res_;
  if (!(v >= -0.5 && v <= cfg_.bins - 0.5)) return -1;
  return std::min(cfg_.bins - 1, static_cast<int>(std::floor(v + 0.5)));
}

uint8_t FlsModel::to_pixel(float power) const { return lut_[std::bit_cast<uint32_t>(power) >> kLutShift]; }

void FlsModel::accumulate(const FlsScene& scene, std::vector<float>& acc) const {
  acc.assign(static_cast<size_t>(cfg_.bins) * cfg_.beams, 0.0f);
  std::vector<UnitPlane> planes;
  planes.reserve(scene.planes.size());
  for (const Plane& pl : scene.planes) {
    const double len = pl.n.norm();
    if (!(len > 0) || !std::isfinite(len) || !std::isfinite(pl.d)) continue;
    const double d = pl.d / len;
    if (!(d < 0)) continue;  // the sonar is not on the water side
    planes.push_back({static_cast<float>(pl.n.x() / len), static_cast<float>(pl.n.y() / len),
                      static_cast<float>(pl.n.z() / len), static_cast<float>(d), static_cast<float>(-d),
                      std::max(0.0f, pl.reflectivity)});
  }
  add_planes(planes, acc.data());
  add_scatterers(scene, planes, acc.data());
}

void FlsModel::add_scatterers(const FlsScene& scene, const std::vector<UnitPlane>& planes, float* acc) const {
  const int nb = cfg_.beams, nr = cfg_.bins;
  const float min_r = static_cast<float>(cfg_.min_range);
  const float inv_dr = static_cast<float>(1 / range_res_);
  const float half_h = static_cast<float>(cfg_.fov_h / 2);
  const float inv_bw = static_cast<float>(1 / beam_width_);
  const float sin_h = static_cast<float>(sin_half_fov_v_), inv_sin_h = static_cast<float>(1 / sin_half_fov_v_);
  const float inv_sigma_b = beam_taps_ ? static_cast<float>(1 / cfg_.beam_spread) : 0.0f;
  const float scale = static_cast<float>(cfg_.source_level / kFullScaleArea);
  const int taps = beam_taps_;
  auto gauss = [this](float x) {
    const int i = static_cast<int>(std::fabs(x) * kGaussStep + 0.5f);
    return i < static_cast<int>(gauss_.size()) ? gauss_[i] : 0.0f;
  };

  for (const Scatterer& s : scene.scatterers) {
    if (!(s.reflectivity > 0 && s.area > 0)) continue;
    const Eigen::Vector3f& p = s.p;
    bool hidden = false;
    for (const UnitPlane& pl : planes)
      hidden |= pl.nx * p.x() + pl.ny * p.y() + pl.nz * p.z() - pl.d < -kOcclusionTolerance;
    if (hidden) continue;
    const float r = p.norm();
    const float v = (r - min_r) * inv_dr;  // fractional bin
    if (!(v >= -1.5f && v <= nr + 0.5f)) continue;
    const float sin_phi = std::fabs(p.z()) / r;  // |φ| <= h  <=>  |sin φ| <= sin h
    if (!(sin_phi <= sin_h)) continue;
    const float u = (std::atan2(p.y(), p.x()) + half_h) * inv_bw - 0.5f;  // fractional beam
    if (!(u >= -0.5f - taps && u <= nb - 0.5f + taps)) continue;
    float cos_inc = 1;
    const float n_len = s.n.norm();
    if (n_len > 0) {
      cos_inc = -s.n.dot(p) / (n_len * r);
      if (!(cos_inc > 0)) continue;
    }
    const int b0 = static_cast<int>(std::lround(v));
    const float bv = bv_of_sin_[static_cast<int>(sin_phi * inv_sin_h * kBvSamples + 0.5f)];
    const float pw = scale * s.reflectivity * s.area * cos_inc * bv * echo_loss_[std::clamp(b0, 0, nr - 1)];
    if (!(pw > 0)) continue;

    const int j0 = static_cast<int>(std::lround(u));
    float wb[2 * 48 + 1];  // taps <= 48 (beam_spread <= 16)
    for (int dj = -taps; dj <= taps; ++dj) wb[dj + taps] = taps ? gauss((j0 + dj - u) * inv_sigma_b) : 1.0f;
    for (int b = std::max(0, b0 - 1); b <= std::min(nr - 1, b0 + 1); ++b) {
      const float wr = pw * gauss((b - v) / kRangeSigmaBins);
      float* row = acc + static_cast<size_t>(b) * nb;
      for (int j = std::max(0, j0 - taps); j <= std::min(nb - 1, j0 + taps); ++j) row[j] += wr * wb[j - j0 + taps];
    }
  }
}

// Per beam, the vertical fan {φ in [-h, h]} meets the plane where n·dir(φ) = -h0 / r, with
// n·dir(φ) = A cos φ + B sin φ = R cos(φ - φ0): φ = φ0 ± a, cos a = -h0 / (r R), a in
// (π/2, π]. Per beam and branch (±) the fan gives an interval of a, hence of bins; then the
// image is filled row by row (contiguous writes) without trigonometry.
void FlsModel::add_planes(const std::vector<UnitPlane>& planes, float* acc) const {
  constexpr double pi = std::numbers::pi;
  const int nb = cfg_.beams, nr = cfg_.bins;
  const double h = half_fov_v_;
  const float inv_sin_h = static_cast<float>(1 / sin_half_fov_v_);
  const float width = static_cast<float>(beam_width_ * beam_weight_sum_);  // beam pattern integral [rad]
  const double scale = cfg_.source_level / kFullScaleArea;
  const size_t np = planes.size();
  // a_of[k * nb + j] = n_k · (cos θ_j, sin θ_j, 0); with n_k,z this gives n_k·dir per beam.
  std::vector<float> a_of(np * nb);
  for (size_t k = 0; k < np; ++k)
    for (int j = 0; j < nb; ++j) a_of[k * nb + j] = planes[k].nx * cos_az_[j] + planes[k].ny * sin_az_[j];
  std::vector<float> c0(nb), s0(nb), h0_over_R(nb);
  std::array<std::vector<int>, 2> lo{std::vector<int>(nb), std::vector<int>(nb)}, hi = lo;
  auto to_bin_lo = [&](double r) {
    return std::max(0, static_cast<int>(std::ceil((r - cfg_.min_range) / range_res_ - 1e-6)));
  };
  auto to_bin_hi = [&](double r) {
    return std::min(nr - 1, static_cast<int>(std::floor((r - cfg_.min_range) / range_res_ + 1e-6)));
  };

  // Beyond the range where every ray of a beam's fan has met some plane, nothing is seen.
  std::vector<double> visible(nb, 2 * cfg_.max_range);
  for (size_t k = 0; k < np; ++k)
    for (int j = 0; j < nb; ++j) {
      const double A = a_of[k * nb + j], B = planes[k].nz, R = std::hypot(A, B);
      if (R < 1e-9) continue;
      const double phi0 = std::atan2(B, A);
      // g(φ) = -cos(φ - φ0) = h0 / (r R); the smallest over the fan gives the last hit.
      const double g_min = std::fabs(phi0) <= h ? -1.0 : std::min(-std::cos(h - phi0), -std::cos(-h - phi0));
      if (g_min > 1e-9) visible[j] = std::min(visible[j], planes[k].h0 / (R * g_min));
    }

  for (size_t i = 0; i < np; ++i) {
    const UnitPlane& pl = planes[i];
    if (!(pl.reflectivity > 0)) continue;
    int row_lo = nr, row_hi = -1;
    for (int j = 0; j < nb; ++j) {
      const double A = a_of[i * nb + j], B = pl.nz, R = std::hypot(A, B);
      for (int br = 0; br < 2; ++br) {
        lo[br][j] = nr;
        hi[br][j] = -1;
      }
      if (R < 1e-9) continue;  // the fan is parallel to the plane
      const double phi0 = std::atan2(B, A);
      for (int br = 0; br < 2; ++br) {
        // φ in [-h, h]: a in [-h - φ0, h - φ0] (branch +) or [φ0 - h, φ0 + h] (branch -), mod 2π.
        const double a_lo = std::remainder(br == 0 ? -h - phi0 : phi0 - h, 2 * pi);
        const double a1 = std::max(a_lo, pi / 2), a2 = std::min(a_lo + 2 * h, pi);
        if (!(a1 < a2)) continue;
        // r = h0 / (R (-cos a)) grows as a falls towards π/2.
        const double g1 = -std::cos(a1), g2 = -std::cos(a2);
        lo[br][j] = to_bin_lo(pl.h0 / (R * g2));
        hi[br][j] = to_bin_hi(g1 > 1e-9 ? std::min(pl.h0 / (R * g1), visible[j]) : visible[j]);
        row_lo = std::min(row_lo, lo[br][j]);
        row_hi = std::max(row_hi, hi[br][j]);
      }
      c0[j] = static_cast<float>(A / R);
      s0[j] = static_cast<float>(B / R);
      h0_over_R[j] = static_cast<float>(pl.h0 / R);
    }
    // The other planes, for occlusion: n_k·dir per beam (others_a), n_k,z and d_k.
    std::vector<const float*> others_a;
    std::vector<float> others_nz, others_d;
    for (size_t k = 0; k < np; ++k)
      if (k != i) {
        others_a.push_back(&a_of[k * nb]);
        others_nz.push_back(planes[k].nz);
        others_d.push_back(planes[k].d - kOcclusionTolerance);
      }
    const int n_others = static_cast<int>(others_a.size());
    const float* const* oa = others_a.data();
    const float *onz = others_nz.data(), *od = others_d.data(), *bv = bv_of_sin_.data();
    // Weight of the point at elevation φ: the vertical pattern, 0 if another plane hides it.
    auto weight = [=](int j, float r, float cos_phi, float sin_phi) {
      const float x = std::min(1.0f, std::fabs(sin_phi) * inv_sin_h);
      float w = bv[static_cast<int>(x * kBvSamples + 0.5f)];
      for (int k = 0; k < n_others; ++k) w = r * (oa[k][j] * cos_phi + onz[k] * sin_phi) < od[k] ? 0.0f : w;
      return w;
    };
    const float base = static_cast<float>(scale * pl.reflectivity * range_res_) * width;
    const int *lo_p = lo[0].data(), *hi_p = hi[0].data(), *lo_m = lo[1].data(), *hi_m = hi[1].data();
    for (int b = row_lo; b <= row_hi; ++b) {
      const float r = ranges_[b], inv_r = inv_range_[b];
      // Grazing angle ψ: sin ψ = h0 / r, the same for every beam.
      const float sin_graze = std::min(1.0f, pl.h0 * inv_r);
      const float cos_graze = std::max(std::sqrt(std::max(0.0f, 1 - sin_graze * sin_graze)), min_cos_graze_[b]);
      const float patch = base * sin_graze * sin_graze * range_loss_[b] / cos_graze;
      float* row = acc + static_cast<size_t>(b) * nb;
      for (int j = 0; j < nb; ++j) {
        const bool plus = b >= lo_p[j] && b <= hi_p[j], minus = b >= lo_m[j] && b <= hi_m[j];
        if (!plus && !minus) continue;
        const float c = std::max(-1.0f, -h0_over_R[j] * inv_r);
        const float sa = std::sqrt(std::max(0.0f, 1 - c * c));
        float w = 0;
        if (plus) w += weight(j, r, c0[j] * c - s0[j] * sa, s0[j] * c + c0[j] * sa);
        if (minus) w += weight(j, r, c0[j] * c + s0[j] * sa, s0[j] * c - c0[j] * sa);
        row[j] += patch * w;
      }
    }
  }
}

namespace {
// Per-thread scratch for the echo power, so render stays const and reentrant.
std::vector<float>& scratch() {
  thread_local std::vector<float> acc;
  return acc;
}
}  // namespace

void FlsModel::render_clean(const FlsScene& scene, cv::Mat& out) const {
  std::vector<float>& acc = scratch();
  accumulate(scene, acc);
  if (!out.isContinuous()) out.release();
  out.create(cfg_.bins, cfg_.beams, CV_8UC1);
  uint8_t* px = out.ptr<uint8_t>();
  for (size_t i = 0; i < acc.size(); ++i) px[i] = to_pixel(acc[i]);
}

void FlsModel::render(const FlsScene& scene, uint64_t ping, cv::Mat& out) const {
  std::vector<float>& acc = scratch();
  accumulate(scene, acc);
  const int nb = cfg_.beams, nr = cfg_.bins;
  const uint64_t key = hash64(cfg_.seed, ping);
  Rng events{hash64(key, kEvents)};

  // Stripes: slot k holds a beam for stripe_persistence_pings pings; slots change at
  // staggered pings. Neighbouring beams are avoided so each stripe stays one column.
  std::vector<float> stripe(nb, 0.0f);
  std::vector<int> taken;
  const uint64_t period = static_cast<uint64_t>(cfg_.stripe_persistence_pings);
  for (int k = 0; k < cfg_.stripe_count; ++k) {
    const uint64_t phase = hash64(cfg_.seed, kStripes, k) % period;
    uint64_t hk = hash64(cfg_.seed, kStripes, k, (ping + phase) / period);
    int beam = 0;
    for (int attempt = 0; attempt < 16; ++attempt, hk = mix64(hk)) {
      beam = static_cast<int>(hk % nb);
      if (std::none_of(taken.begin(), taken.end(), [&](int t) { return std::abs(t - beam) <= 1; })) break;
    }
    taken.push_back(beam);
    stripe[beam] += static_cast<float>(cfg_.stripe_strength * (0.6 + 0.8 * unit_double(mix64(hk ^ kGolden))));
  }

  // DVL burst: an arc at one range across all beams.
  std::vector<float> burst(nr, 0.0f);
  if (events.uniform() < cfg_.dvl_burst_probability) {
    const double rc = cfg_.min_range + events.uniform() * (cfg_.max_range - cfg_.min_range);
    const double sigma = cfg_.dvl_burst_width / 2;
    for (int b = 0; b < nr; ++b) {
      const double z = (ranges_[b] - rc) / sigma;
      if (std::fabs(z) < 4) burst[b] = static_cast<float>(cfg_.dvl_burst_level * std::exp(-0.5 * z * z));
    }
  }

  // Spikes: (cell, power), merged where blobs overlap.
  std::vector<std::pair<uint32_t, float>> spikes;
  const int n_spikes = poisson(events, cfg_.spikes_per_ping);
  for (int s = 0; s < n_spikes; ++s) {
    const int b0 = static_cast<int>(events.below(nr)), j0 = static_cast<int>(events.below(nb));
    const int height = 1 + static_cast<int>(events.below(3)), width = 1 + static_cast<int>(events.below(2));
    const float power = static_cast<float>(cfg_.spike_level * (0.5 + events.uniform()));
    for (int b = b0; b < std::min(nr, b0 + height); ++b)
      for (int j = j0; j < std::min(nb, j0 + width); ++j)
        spikes.emplace_back(static_cast<uint32_t>(b * nb + j), power);
  }
  std::sort(spikes.begin(), spikes.end());

  if (!out.isContinuous()) out.release();
  out.create(nr, nb, CV_8UC1);
  uint8_t* px = out.ptr<uint8_t>();
  const uint64_t pixel_key = hash64(key, kPixels);
  const float* expq = exp_quantiles_.data();
  const float speckle_mix = static_cast<float>(cfg_.speckle), speckle_base = 1 - speckle_mix;
  constexpr uint64_t kExpMask = (1u << kExpBits) - 1;
  // Counter-based: the power of cell idx can be recomputed (for the spikes below).
  auto power_at = [&](size_t idx, float noise_power) {
    const uint64_t r = mix64(pixel_key + idx * kGolden);
    const float e1 = expq[r & kExpMask], e2 = expq[(r >> kExpBits) & kExpMask];
    return acc[idx] * (speckle_base + speckle_mix * e1) + noise_power * e2;
  };
  // Noise power of a cell: floor (+ DVL burst) + stripe excess, identical in both loops.
  auto noise_at = [&](int b, int j) {
    return (noise_floor_[b] + burst[b]) + (noise_floor_[b] * stripe_ramp_[b]) * stripe[j];
  };
  for (int b = 0; b < nr; ++b) {
    const float floor_b = noise_floor_[b] + burst[b], stripe_b = noise_floor_[b] * stripe_ramp_[b];
    const size_t row = static_cast<size_t>(b) * nb;
    for (int j = 0; j < nb; ++j) px[row + j] = to_pixel(power_at(row + j, floor_b + stripe_b * stripe[j]));
  }
  for (size_t s = 0; s < spikes.size();) {
    const uint32_t idx = spikes[s].first;
    float extra = 0;
    for (; s < spikes.size() && spikes[s].first == idx; ++s) extra += spikes[s].second;
    px[idx] = to_pixel(power_at(idx, noise_at(static_cast<int>(idx / nb), static_cast<int>(idx % nb))) + extra);
  }
}

}  // namespace dockline::sim
