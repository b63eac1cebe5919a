#pragma once
// Forward-looking sonar image model, Teledyne BlueView M900-like (paper §3.1, Fig. 9-10).
//
// Renders a polar image (rows = range bins, cols = beams) of a scene given in the sonar
// frame (x forward, y right, z down; azimuth θ = atan2(y, x), elevation φ = atan2(z, ρ),
// eq. (1)). The image is built in "display power" P, where P = 1 is full scale (pixel 255)
// at gain_db = 0, and mapped to 8 bits by
//
//   pixel = round(255 · min(1, (g · P)^display_gamma)),   g = 10^(gain_db / 10)
//
// (display_gamma = 0.5: pixel proportional to echo amplitude). Gain therefore raises
// echoes, noise and artifacts alike.
//
// Echo of a scatterer (before speckle and gain):
//   P = source_level · reflectivity · area / kFullScaleArea · max(0, cos incidence)
//       · Bv(φ) · 10^(−echo_loss_db_per_m · r / 10)
// spread across beams with a Gaussian (σ = beam_spread beam widths, peak 1) and over ±1 bin
// in range (σ = 0.5 bin). Two-way spreading is taken as compensated by the sonar's
// time-varying gain; echo_loss_db_per_m is what the TVG leaves (absorption it does not
// fully undo), while the TVG amplifies the receiver noise: the noise floor grows by
// noise_growth_db_per_m. Bv is the vertical beam pattern, a Gaussian main lobe: 1 on axis,
// −3 dB at ±fov_v/2 (the nominal fan), −12 dB at ±fov_v, nothing beyond ±vertical_extent ·
// fov_v/2 (default 1: cut at the nominal fan; 2 lets a strong target just outside it show,
// as on a real sonar, but see the README's "Table 3" on what that did to the mission).
//
// Planes (seabed, walls): per beam, the vertical fan's intersection with the plane; a
// Lambert-like patch P = source_level · reflectivity · sin²(grazing) · patch area /
// kFullScaleArea · Bv · loss, the patch being the part of the plane one beam (its Gaussian
// pattern) and one bin cover. Planes occlude: nothing on the far side of any plane
// (n·x < d) is seen, so walls hide what lies behind them. No shadows behind scatterers.
//
// Per ping (render): speckle P·((1 − speckle) + speckle·E), E ~ Exp(1); additive noise
// (noise floor · (1 + stripes) + DVL burst)·E'; sparse electronic spikes added after
// that (no speckle). Everything is seeded from (seed, ping): deterministic.
#include <cstdint>
#include <numbers>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace dockline::sim {

struct FlsConfig {
  int beams = 512;                    // [-] 1..2048
  int bins = 500;                     // [-] 1..4096
  double fov_h = 130.0 * std::numbers::pi / 180;  // [rad] horizontal field of view, (0, pi)
  double fov_v = 20.0 * std::numbers::pi / 180;   // [rad] vertical field of view (-3 dB), (0, pi)
  double vertical_extent = 1.0;       // [-] 1..4: the main lobe is rendered out to this × fov_v/2
  double min_range = 0.5;             // [m] centre of bin 0, > 0
  double max_range = 60.0;            // [m] centre of the last bin, > min_range
  double sound_speed = 1500.0;        // [m/s] > 0
  double gain_db = 0.0;               // [dB] receiver gain, -100..100; raises signal, noise, artifacts
  double source_level = 1.0;          // [-] scale of target echoes, >= 0
  double echo_loss_db_per_m = 0.1;    // [dB/m] two-way loss left after the TVG, 0..10
  double noise = 0.002;               // [display power] additive noise floor at min_range, >= 0
  double noise_growth_db_per_m = 0.15;  // [dB/m] growth of the noise floor with range (TVG), 0..10
  double speckle = 0.8;               // [-] 0..1: 0 none, 1 fully developed (Rayleigh amplitude)
  // Constant-azimuth stripes (uneven transducer sensitivity, paper Fig. 10a): stripe_count
  // beams carry extra noise power, stripe_strength × noise floor at max_range (a fifth of
  // that at min_range), scaled by a per-stripe factor 0.6..1.4. Each stripe keeps its beam
  // for stripe_persistence_pings pings, then moves; the stripes change at staggered pings.
  int stripe_count = 6;               // [-] 0..beams
  double stripe_strength = 3.0;       // [-] >= 0
  int stripe_persistence_pings = 100;  // [pings] >= 1
  // Sparse electronic spikes: Poisson count per ping, each a 1..3 bin × 1..2 beam blob of
  // power spike_level × 0.5..1.5 at a random cell, new every ping.
  double spikes_per_ping = 20.0;      // [1/ping] 0..10000
  double spike_level = 2.0;           // [display power] >= 0
  // DVL interference: with this probability per ping, an arc across all beams at a random
  // range, Gaussian in range (σ = dvl_burst_width / 2), peak power dvl_burst_level (speckled).
  double dvl_burst_probability = 0.05;  // [-] 0..1
  double dvl_burst_level = 0.05;      // [display power] >= 0
  double dvl_burst_width = 1.0;       // [m] > 0
  double beam_spread = 1.0;           // [beam widths] σ of the spreading across beams, 0..16
  double display_gamma = 0.5;         // [-] (0, 2]: exponent of the 8-bit mapping
  uint64_t seed = 1;
};

// A small patch of a surface. Sonar frame [m]; n: outward surface normal (any length,
// zero = omnidirectional); reflectivity [0..1]; area [m²] of the patch.
struct Scatterer {
  Eigen::Vector3f p;
  Eigen::Vector3f n;
  float reflectivity;
  float area;
};

// Points x with n·x = d in the sonar frame; n (any non-zero length) points towards the
// water, where the sonar is (n·0 > d). reflectivity 0 (the sea surface) still occludes.
// A plane with the sonar on its far side, or n = 0, is ignored.
struct Plane {
  Eigen::Vector3d n;
  double d;
  float reflectivity;
};

struct FlsScene {
  std::vector<Scatterer> scatterers;
  std::vector<Plane> planes;
};

class FlsModel {
 public:
  // reflectivity × area of a scatterer facing the sonar that reaches full scale at gain 0,
  // without range loss [m²].
  static constexpr double kFullScaleArea = 0.01;

  // Throws std::invalid_argument naming the field ("FlsConfig.beams ...") for a bad value.
  explicit FlsModel(const FlsConfig& cfg);

  const FlsConfig& config() const { return cfg_; }
  const std::vector<float>& beam_azimuths() const { return azimuths_; }  // [rad] beam centres, increasing
  const std::vector<float>& bin_ranges() const { return ranges_; }       // [m] bin centres, min..max
  double beam_width() const { return beam_width_; }                      // [rad] fov_h / beams
  double range_resolution() const { return range_res_; }                 // [m per bin]
  double max_ping_rate() const;                                          // [Hz] sound_speed / (2 max_range)
  // Nearest beam (bin); -1 outside the fan (outside the bins' extent, half a bin beyond
  // min_range and max_range).
  int beam_of(double azimuth) const;
  int bin_of(double range) const;

  // Ping `ping` of `scene`: out becomes CV_8UC1, rows = bins, cols = beams, continuous, so
  // out.data[bin * beams + beam] is the marine_acoustic_msgs layout. Same config, scene
  // and ping give identical bytes; another ping or seed gives other noise.
  void render(const FlsScene& scene, uint64_t ping, cv::Mat& out) const;
  // The same scene without speckle, noise or artifacts (ground truth, tests).
  void render_clean(const FlsScene& scene, cv::Mat& out) const;

 private:
  struct UnitPlane;
  // Echo power of the scene per cell (bins × beams), before speckle and noise.
  void accumulate(const FlsScene& scene, std::vector<float>& acc) const;
  void add_scatterers(const FlsScene& scene, const std::vector<UnitPlane>& planes, float* acc) const;
  void add_planes(const std::vector<UnitPlane>& planes, float* acc) const;
  uint8_t to_pixel(float power) const;

  FlsConfig cfg_;
  std::vector<float> azimuths_, ranges_;
  std::vector<float> cos_az_, sin_az_;
  double beam_width_ = 0, range_res_ = 0;
  double half_fov_v_ = 0, sin_half_fov_v_ = 0;
  int beam_taps_ = 0;              // beam kernel half-width [beams]
  double beam_weight_sum_ = 1;     // Σ of the beam kernel over integer offsets
  std::vector<float> echo_loss_;   // per bin
  std::vector<float> noise_floor_; // per bin
  std::vector<float> stripe_ramp_; // per bin, 0.2..1
  std::vector<float> inv_range_, range_loss_, min_cos_graze_;  // per bin, for the planes
  std::vector<float> gauss_;       // exp(-x²/2) sampled at x = i / kGaussStep
  std::vector<float> bv_of_sin_;   // Bv as a function of |sin φ| / sin(fov_v/2)
  std::vector<float> exp_quantiles_;  // Exp(1) quantiles, 4096
  std::vector<uint8_t> lut_;          // pixel from float bits >> 15
};

}  // namespace dockline::sim
