#pragma once
// Physical layout of the deployable docking station (paper §2.1, Table 1, Fig. 3-4),
// a description of the real dock, used by the vehicle's detectors and the simulator alike.
//
// Docking-component frame "comp": origin at the centre of the enclosure, z down
// (along the lifting cable, away from the surface), x towards marker 0, y = z × x.
// Markers sit on four faces around the enclosure: marker k faces outward along
// the direction at yaw k·90° (k = 0: +x, 1: +y, 2: -x, 3: -y), upright (the marker's
// top edge towards -z, the surface).
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

namespace dockline {

struct DockGeometry {
  // Docking component (acrylic enclosure, 6 in diameter).
  double enclosure_diameter = 0.1524;  // [m]
  double enclosure_height = 0.40;      // [m]
  // Backlit ArUco markers on white diffusing ABS plates.
  int aruco_dictionary = 0;            // cv::aruco::DICT_4X4_50
  std::array<int, 4> marker_ids{0, 1, 2, 3};
  double marker_size = 0.12;           // [m] side of the black pattern incl. its border
  double plate_size = 0.16;            // [m] side of the white plate behind it
  double marker_standoff = 0.085;      // [m] plate distance from the enclosure axis
  double marker_z = 0.0;               // [m] marker centre along comp z
  // Guiding LEDs inside the enclosure (glow around the axis) and the white buoy above.
  double led_z = 0.0;                  // [m]
  double led_radius = 0.05;            // [m] apparent radius of the glow source
  double buoy_diameter = 0.20;         // [m]
  double buoy_z = -0.60;               // [m] buoy centre (above the component)
  // Electromagnet below the enclosure (latch plate contact point).
  double magnet_z = 0.25;              // [m]
  // Surface platform: aluminium frame with two cylindrical floaters (1.4 x 2.6 x 1.48 m).
  double platform_length = 2.6;        // [m] along platform x
  double platform_width = 1.4;         // [m] along platform y
  double platform_height = 1.48;       // [m]
  double floater_diameter = 0.40;      // [m]
  double floater_spacing = 1.0;        // [m] between floater axes (the AUV lifts between them)
  double platform_draft = 0.30;        // [m] depth of the floaters' axes below the surface

  // Corner k (0..3: top-left, top-right, bottom-right, bottom-left as ArUco orders
  // them, seen from the front) of marker `m` in the comp frame.
  Eigen::Vector3d marker_corner(int m, int k) const {
    const Eigen::Vector3d out = marker_normal(m);
    const Eigen::Vector3d up(0, 0, -1);
    // A viewer in front of the marker (looking along -out, up = -z) has its right at out × z.
    const Eigen::Vector3d right = out.cross(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d c = out * marker_standoff + Eigen::Vector3d(0, 0, marker_z);
    const double h = marker_size / 2;
    static constexpr int sx[4] = {-1, 1, 1, -1};
    static constexpr int sy[4] = {1, 1, -1, -1};
    return c + right * (sx[k] * h) + up * (sy[k] * h);
  }
  Eigen::Vector3d marker_normal(int m) const {
    const double yaw = m * 1.5707963267948966;
    return {std::cos(yaw), std::sin(yaw), 0.0};
  }
};

}  // namespace dockline
