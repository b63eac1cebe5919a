#pragma once
// Frames of the vehicle (ARCHITECTURE §4): world NED, body FRD (x forward, y right,
// z down), sensor frames (sonar x forward / y right / z down, camera optical x right /
// y down / z forward), and where the sensors sit on the vehicle. One place for the
// rotations that the detectors, fusion, guidance and the simulator all need.
#include <string>

#include <Eigen/Geometry>

namespace dockline {

class ParamSchema;
class Params;

// R_n_b = Rz(yaw) Ry(pitch) Rx(roll): body FRD -> NED (ZYX Euler angles, rad).
Eigen::Matrix3d body_to_ned_rotation(double roll, double pitch, double yaw);
inline Eigen::Matrix3d body_to_ned_rotation(const Eigen::Vector3d& rpy) {
  return body_to_ned_rotation(rpy.x(), rpy.y(), rpy.z());
}
// A rotation about NED z (heading), e.g. the docking component's yaw.
Eigen::Matrix3d yaw_rotation(double yaw);

// Camera optical frame -> a forward-looking sensor frame (x forward, y right, z down):
// optical z = forward, optical x = right, optical y = down.
Eigen::Matrix3d forward_from_optical();

// Where a sensor sits on the vehicle: its origin in the body frame and a downward
// tilt (pitch of the sensor's x axis below the body's x axis).
struct SensorMount {
  Eigen::Vector3d t_body{Eigen::Vector3d::Zero()};  // [m]
  double tilt_down{0.0};                            // [rad]

  // Sensor frame (x forward, y right, z down) -> body.
  Eigen::Matrix3d R_body_sensor() const;
  Eigen::Isometry3d T_body_sensor() const;
  // A camera: optical frame -> body (R_body_sensor * forward_from_optical).
  Eigen::Matrix3d R_body_optical() const;
};

// The vehicle's sensor mounts, declared once (config/vehicle.yaml) and read by every
// component that needs them, on the vehicle and in the simulator alike.
struct VehicleMounts {
  SensorMount sonar;
  SensorMount camera;
};

// Declares the required parameters sonar_mount.xyz [m], sonar_mount.tilt_deg [deg],
// camera_mount.xyz, camera_mount.tilt_deg (no defaults: a mount is a fact of the vehicle).
void declare_vehicle_mounts(ParamSchema& s);
// Reads them; throws Error naming the key if an xyz is not 3 values.
VehicleMounts vehicle_mounts(const Params& p);
// Reads them from a parameter file's `/**` section (config/vehicle.yaml), for tools that
// run the algorithms without components (evaluations, benchmarks).
VehicleMounts load_vehicle_mounts(const std::string& path);

}  // namespace dockline
