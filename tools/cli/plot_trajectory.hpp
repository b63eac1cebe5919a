#pragma once
// Trajectory figure (paper Fig. 17 / 24): the vehicle's path in top and side views, the
// dock estimates coloured by source, the goal points and the ground truth; a full view
// and a close-up of the terminal phase. Shared by `mission run` and `plot trajectory`.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dockline::cli {

struct TrajectoryData {
  std::string title;
  std::vector<Eigen::Vector3d> vehicle_truth;   // NED [m]
  std::vector<Eigen::Vector3d> vehicle_nav;     // NED [m], the vehicle's own navigation
  std::vector<Eigen::Vector3d> dock_truth;      // NED [m]
  std::array<std::vector<Eigen::Vector3d>, 4> fixes;  // by DockFix__SOURCE_* (FLS, FLS-FLC, ArUco, EM)
  std::vector<Eigen::Vector3d> estimates;       // dock/estimate (valid ones)
  std::vector<Eigen::Vector3d> goals;           // guidance goal points
  std::vector<std::pair<Eigen::Vector3d, std::string>> events;  // state changes at the vehicle's position
};

// Writes a PNG; throws Error when nothing can be drawn or the file cannot be written.
void plot_trajectory(const TrajectoryData& d, const std::string& path);

// Axis ticks of this figure and of `plot heave`: about six per span, 1, 2 or 5 times a
// power of ten; labels in %g with rounding noise around zero shown as 0.
double tick_step(double span);
std::string tick_label(double v);

}  // namespace dockline::cli
