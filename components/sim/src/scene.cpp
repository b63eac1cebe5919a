#include "dockline/sim/scene.hpp"

#include <cmath>

namespace dockline::sim {

namespace {

void add(std::vector<Scatterer>& v, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double refl, double area) {
  v.push_back({p.cast<float>(), n.cast<float>(), static_cast<float>(refl), static_cast<float>(area)});
}

// Surface of a cylinder along `axis` (unit), centre c, radius r, length L.
void cylinder(std::vector<Scatterer>& v, const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double r, double L,
              double refl, double spacing) {
  Eigen::Vector3d a = axis.normalized();
  Eigen::Vector3d u = a.unitOrthogonal(), w = a.cross(u);
  int na = std::max(8, static_cast<int>(std::ceil(2 * M_PI * r / spacing)));
  int nl = std::max(2, static_cast<int>(std::ceil(L / spacing)));
  double area = (2 * M_PI * r / na) * (L / nl);
  for (int i = 0; i < nl; ++i)
    for (int j = 0; j < na; ++j) {
      double ang = 2 * M_PI * j / na;
      Eigen::Vector3d n = std::cos(ang) * u + std::sin(ang) * w;
      add(v, c + a * (-L / 2 + (i + 0.5) * L / nl) + r * n, n, refl, area);
    }
}

void sphere(std::vector<Scatterer>& v, const Eigen::Vector3d& c, double r, double refl, double spacing) {
  int n = std::max(12, static_cast<int>(std::ceil(4 * M_PI * r * r / (spacing * spacing))));
  double area = 4 * M_PI * r * r / n;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    double y = 1 - 2 * (i + 0.5) / n, rad = std::sqrt(1 - y * y), th = golden * i;
    Eigen::Vector3d d(std::cos(th) * rad, y, std::sin(th) * rad);
    add(v, c + r * d, d, refl, area);
  }
}

// An axis-aligned box (in its frame): the faces below `waterline_z` (z down) only.
void box(std::vector<Scatterer>& v, const Eigen::Vector3d& c, const Eigen::Vector3d& size, double refl, double spacing,
         double waterline_z) {
  for (int axis = 0; axis < 3; ++axis)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      int n1 = std::max(1, static_cast<int>(std::ceil(size[a1] / spacing)));
      int n2 = std::max(1, static_cast<int>(std::ceil(size[a2] / spacing)));
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sgn;
      double area = size[a1] / n1 * size[a2] / n2;
      for (int i = 0; i < n1; ++i)
        for (int j = 0; j < n2; ++j) {
          Eigen::Vector3d p = c;
          p[axis] += sgn * size[axis] / 2;
          p[a1] += -size[a1] / 2 + (i + 0.5) * size[a1] / n1;
          p[a2] += -size[a2] / 2 + (j + 0.5) * size[a2] / n2;
          if (p.z() >= waterline_z) add(v, p, n, refl, area);
        }
    }
}

}  // namespace

FlsConfig fls_config_for(const Scenario& sc, FlsConfig c) {
  c.sound_speed = sc.sound_speed;
  // The scenario sets how hard the sea is for the sonar (paper Table 3, Fig. 22).
  c.noise *= sc.sonar_noise;
  c.speckle = std::min(1.0, c.speckle * std::max(0.5, sc.sonar_noise));
  c.stripe_count = sc.sonar_stripes;
  c.spikes_per_ping = sc.sonar_spikes;
  c.dvl_burst_probability = sc.dvl_interference;
  c.echo_loss_db_per_m = sc.sonar_echo_loss;
  c.noise_growth_db_per_m = sc.sonar_noise_growth;
  return c;
}

uint64_t sonar_seed(const Scenario& sc) { return sc.seed * 7919 + 17; }
uint64_t camera_seed(const Scenario& sc) { return sc.seed * 104729 + 3; }

Eigen::Isometry3d body_to_world(const Eigen::Vector3d& p, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = body_to_ned_rotation(rpy);
  T.translation() = p;
  return T;
}

Eigen::Isometry3d sensor_to_world(const WorldPoses& w, const SensorMount& m) {
  Eigen::Isometry3d body = body_to_world(w.vehicle_p, w.vehicle_rpy);
  return body * m.T_body_sensor();
}

FlsSceneBuilder::FlsSceneBuilder(const Scenario& sc, const DockGeometry& g) : sc_(sc) {
  // Docking component (acrylic enclosure with aluminium end caps, magnet below, buoy above).
  Object comp{{}, Object::Frame::Component};
  cylinder(comp.local, {0, 0, 0}, Eigen::Vector3d::UnitZ(), g.enclosure_diameter / 2, g.enclosure_height, 0.9, 0.03);
  box(comp.local, {0, 0, g.magnet_z}, {0.12, 0.12, 0.08}, 1.0, 0.03, -1e9);
  for (int m = 0; m < 4; ++m) {
    Eigen::Vector3d n = g.marker_normal(m);
    box(comp.local, n * g.marker_standoff + Eigen::Vector3d(0, 0, g.marker_z),
        Eigen::Vector3d(std::abs(n.x()) > 0.5 ? 0.01 : g.plate_size, std::abs(n.y()) > 0.5 ? 0.01 : g.plate_size, g.plate_size),
        0.6, 0.04, -1e9);
  }
  sphere(comp.local, {0, 0, g.buoy_z}, g.buoy_diameter / 2, 0.5, 0.04);
  objects_.push_back(std::move(comp));
  // Surface platform: two floaters along x, aluminium frame (only what is under water reflects).
  Object plat{{}, Object::Frame::Platform};
  for (int s = -1; s <= 1; s += 2) {
    std::vector<Scatterer> f;
    cylinder(f, {0, s * g.floater_spacing / 2, g.platform_draft}, Eigen::Vector3d::UnitX(), g.floater_diameter / 2,
             g.platform_length, 1.0, 0.08);
    for (auto& p : f)
      if (p.p.z() > 0.02) plat.local.push_back(p);
  }
  for (int s = -1; s <= 1; s += 2)
    cylinder(plat.local, {s * (g.platform_length / 2 - 0.1), 0, g.platform_draft + 0.3}, Eigen::Vector3d::UnitY(), 0.03,
             g.platform_width, 0.9, 0.08);
  objects_.push_back(std::move(plat));
  // Static distractors in the world frame.
  Object stat{{}, Object::Frame::World};
  if (sc.vessel)
    box(stat.local, sc.vessel_position + Eigen::Vector3d(0, 0, sc.vessel_draft / 2),
        {sc.vessel_length, sc.vessel_beam, sc.vessel_draft}, 1.0, 0.25, 0.05);
  for (std::size_t i = 0; i + 1 < sc.extra_floaters.size(); i += 2)
    sphere(stat.local, {sc.extra_floaters[i], sc.extra_floaters[i + 1], 0.1}, 0.25, 0.9, 0.06);
  if (!stat.local.empty()) objects_.push_back(std::move(stat));
}

std::size_t FlsSceneBuilder::scatterer_count() const {
  std::size_t n = 0;
  for (auto& o : objects_) n += o.local.size();
  return n;
}

void FlsSceneBuilder::build(const WorldPoses& w, const SensorMount& mount, FlsScene& out) const {
  out.scatterers.clear();
  out.planes.clear();
  const Eigen::Isometry3d world_to_sonar = sensor_to_world(w, mount).inverse();
  Eigen::Isometry3d comp = Eigen::Isometry3d::Identity();
  comp.linear() = yaw_rotation(w.component_yaw);
  comp.translation() = w.component_p;
  Eigen::Isometry3d plat = body_to_world(w.platform_p, w.platform_rpy);
  for (auto& o : objects_) {
    Eigen::Isometry3d T = world_to_sonar;
    if (o.frame == Object::Frame::Component) T = world_to_sonar * comp;
    if (o.frame == Object::Frame::Platform) T = world_to_sonar * plat;
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    for (auto& s : o.local) out.scatterers.push_back({R * s.p + t, R * s.n, s.reflectivity, s.area});
  }
  // Planes: n·x = d in the world (n towards the water), moved into the sonar frame.
  auto plane = [&](const Eigen::Vector3d& n_w, double d_w, float refl) {
    Eigen::Vector3d n_s = world_to_sonar.linear() * n_w;
    // x_w = R_ws x_s + t  =>  n_w·(R x_s + t) = d  =>  (R^T n_w)·x_s = d - n_w·t
    Eigen::Isometry3d s2w = world_to_sonar.inverse();
    double d_s = d_w - n_w.dot(s2w.translation());
    out.planes.push_back({n_s, d_s, refl});
  };
  plane({0, 0, -1}, -sc_.seabed_depth, static_cast<float>(sc_.seabed_reflectivity));  // seabed, facing up
  if (sc_.pool) {
    const double hl = sc_.pool_length / 2, hw = sc_.pool_width / 2;
    const auto& c = sc_.pool_center;
    const auto wr = static_cast<float>(sc_.pool_wall_reflectivity);
    plane({1, 0, 0}, c.x() - hl, wr);    // south wall facing north
    plane({-1, 0, 0}, -(c.x() + hl), wr);
    plane({0, 1, 0}, c.y() - hw, wr);
    plane({0, -1, 0}, -(c.y() + hw), wr);
  }
}

Eigen::Isometry3d camera_to_world(const WorldPoses& w, const SensorMount& m) {
  Eigen::Isometry3d opt = Eigen::Isometry3d::Identity();
  opt.linear() = forward_from_optical();
  return sensor_to_world(w, m) * opt;
}

CameraScene build_camera_scene(const Scenario& sc, const DockGeometry& g, const WorldPoses& w, const SensorMount& m) {
  CameraScene s;
  const Eigen::Isometry3d cam = camera_to_world(w, m);
  const Eigen::Isometry3d world_to_cam = cam.inverse();
  Eigen::Isometry3d comp = Eigen::Isometry3d::Identity();
  comp.linear() = yaw_rotation(w.component_yaw);
  comp.translation() = w.component_p;
  s.T_cam_comp = world_to_cam * comp;
  s.up_cam = world_to_cam.linear() * Eigen::Vector3d(0, 0, -1);
  s.camera_depth = std::max(0.05, cam.translation().z());
  const Eigen::Isometry3d plat = body_to_world(w.platform_p, w.platform_rpy);
  for (int k = -1; k <= 1; k += 2)
    s.floaters.push_back(world_to_cam * (plat * Eigen::Vector3d(0, k * g.floater_spacing / 2, g.platform_draft)));
  s.floater_axis_cam = world_to_cam.linear() * (plat.linear() * Eigen::Vector3d::UnitX());
  s.env.attenuation = sc.attenuation;
  s.env.backscatter = sc.backscatter;
  s.env.ambient = sc.ambient * std::exp(-0.1 * s.camera_depth);  // daylight fades with depth
  s.env.sun_glints = sc.sun_glints;
  s.env.led_intensity = sc.led_power;
  s.env.forward_scatter = sc.forward_scatter;
  s.env.auto_exposure = sc.auto_exposure;
  s.env.halo = sc.led_halo;
  return s;
}

}  // namespace dockline::sim
