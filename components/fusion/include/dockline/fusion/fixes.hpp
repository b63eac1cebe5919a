#pragma once
// Dock fixes from the vehicle's sensors, in NED: FLS only (depth assumed), FLS + camera
// (eq. 12-13 for any mount), ArUco. Shared by the fusion component and the evaluation.
#include <optional>
#include <vector>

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
  double target_radius = 0.076;                 // [m] the enclosure's radius (its front face echoes)
  // FLS-FLC only in the near field (paper §3: it begins ~10 m out): farther, the sonar's
  // object is the surface platform, whose echo and extent do not give the LEDs' range.
  double fuse_max_range = 10.0;                 // [m]
};

class FixBuilder {
 public:
  explicit FixBuilder(const FixConfig& c);
  const Extrinsics& extrinsics() const { return ext_; }
  const Mount& camera_mount() const { return cam_; }
  // The camera window of a sonar return (eq. 14-16); half_aperture overrides the FLS's
  // vertical half aperture (e.g. wider for a return predicted from the estimate).
  Roi roi(const SonarReturn& s, double auv_depth, const Intrinsics& k, int w, int h,
          std::optional<double> half_aperture = std::nullopt) const;
  Fix fls_only(const SonarReturn& s, const NavPose& nav, double t) const;
  // Empty when the camera ray cannot reach range r or the directions do not register.
  std::optional<Fix> fls_flc(const SonarReturn& s, double u, double v, const Intrinsics& k, const NavPose& nav, double t,
                             Eigen::Vector3d* p_cam = nullptr) const;
  // Registration over every LED blob (pixels, full sensor): the blob whose camera azimuth
  // agrees best with the sonar's (within registration_tol) gives the fix; `chosen` is its
  // index, -1 when none registers.
  std::optional<Fix> fls_flc_best(const SonarReturn& s, const std::vector<Eigen::Vector2d>& pixels, const Intrinsics& k,
                                  const NavPose& nav, double t, int* chosen = nullptr,
                                  Eigen::Vector3d* p_cam = nullptr) const;
  // The range to the component's centre from a sonar object's centroid range and its extent
  // along range: the front face echoes first, the clutter behind it (walls, the platform's
  // frame) lengthens the centroid (by at most 0.5 m taken back); used for FLS-FLC fusion,
  // where the component is the target.
  double centre_range(double centroid_range, double range_extent) const {
    return std::max(0.1, centroid_range - std::min(0.5 * range_extent, 0.5) + c_.target_radius);
  }
  // Where a point (NED) lies for the sonar: its slant range and azimuth (to place the
  // camera's window from the dock estimate when the sonar has lost the dock).
  SonarReturn sonar_return_of(const Eigen::Vector3d& p_ned, const NavPose& nav) const;
  Fix aruco(const Eigen::Vector3d& p_cam, const Eigen::Matrix3d& cov_cam, const NavPose& nav, double t) const;
  // EM locator: the beacon relative to the vehicle origin in the body frame (em/fix).
  Fix em(const Eigen::Vector3d& p_body, const Eigen::Matrix3d& cov_body, const NavPose& nav, double t) const;

 private:
  // The FLS-FLC fix of an already fused, registered camera-frame point pc.
  Fix fls_flc_at(const SonarReturn& s, double u, double v, const Intrinsics& k, const NavPose& nav, double t,
                 const Eigen::Vector3d& pc, Eigen::Vector3d* p_cam) const;
  FixConfig c_;
  Extrinsics ext_;
  Mount cam_;
};

}  // namespace dockline::fusion
