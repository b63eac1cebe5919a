#pragma once
// Dock fixes from the vehicle's sensors, in NED: FLS only (depth assumed), FLS + camera
// (eq. 12-13 for any mount), ArUco. Shared by the fusion component and the evaluation.
#include <optional>

#include "dockline/base/frames.hpp"

#include "dockline/fusion/dock_tracker.hpp"
#include "dockline/fusion/fusion.hpp"

namespace dockline::fusion {

struct FixConfig {
  VehicleMounts mounts;                         // sonar and camera on the vehicle (config/vehicle.yaml)
  double dock_depth = 2.5;                      // [m] assumed for FLS-only fixes
  double depth_min = 0.5, depth_max = 6.0;      // [m] deployment limits (eq. 16)
  double roi_half_width = 0.6;                  // [m] w (eq. 14)
  double fls_half_aperture = 10.0 * M_PI / 180;  // [rad]
  double registration_tol = 3.0 * M_PI / 180;   // [rad]
  SensorNoise noise{0.05, 0.5 * M_PI / 180, 3.0, 3.0};
};

class FixBuilder {
 public:
  explicit FixBuilder(const FixConfig& c);
  const Extrinsics& extrinsics() const { return ext_; }
  const Mount& camera_mount() const { return cam_; }
  Roi roi(const SonarReturn& s, double auv_depth, const Intrinsics& k, int w, int h) const;
  Fix fls_only(const SonarReturn& s, const NavPose& nav, double t) const;
  // Empty when the camera ray cannot reach range r or the directions do not register.
  std::optional<Fix> fls_flc(const SonarReturn& s, double u, double v, const Intrinsics& k, const NavPose& nav, double t,
                             Eigen::Vector3d* p_cam = nullptr) const;
  Fix aruco(const Eigen::Vector3d& p_cam, const Eigen::Matrix3d& cov_cam, const NavPose& nav, double t) const;
  // EM locator: the beacon relative to the vehicle origin in the body frame (em/fix).
  Fix em(const Eigen::Vector3d& p_body, const Eigen::Matrix3d& cov_body, const NavPose& nav, double t) const;

 private:
  FixConfig c_;
  Extrinsics ext_;
  Mount cam_;
};

}  // namespace dockline::fusion
