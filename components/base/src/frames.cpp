#include "dockline/base/frames.hpp"

#include <cmath>

#include "dockline/base/error.hpp"
#include "dockline/base/params.hpp"

namespace dockline {

Eigen::Matrix3d body_to_ned_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d yaw_rotation(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

Eigen::Matrix3d forward_from_optical() {
  Eigen::Matrix3d R;
  R << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return R;
}

// Tilting the sensor down is a negative pitch about body y (FRD: positive pitch = nose up).
Eigen::Matrix3d SensorMount::R_body_sensor() const {
  return Eigen::AngleAxisd(-tilt_down, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

Eigen::Isometry3d SensorMount::T_body_sensor() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_body_sensor();
  T.translation() = t_body;
  return T;
}

Eigen::Matrix3d SensorMount::R_body_optical() const { return R_body_sensor() * forward_from_optical(); }

void declare_vehicle_mounts(ParamSchema& s) {
  for (const char* sensor : {"sonar", "camera"}) {
    const std::string k = std::string(sensor) + "_mount.";
    s.add_doubles(k + "xyz", std::nullopt, "m", std::string(sensor) + " origin in the body frame [x fwd, y right, z down]")
        .read_only();
    s.add_double(k + "tilt_deg", std::nullopt, "deg", std::string("downward tilt of the ") + sensor)
        .range(-60, 60)
        .read_only();
  }
}

VehicleMounts vehicle_mounts(const Params& p) {
  auto read = [&](const std::string& sensor) {
    auto xyz = p.get<std::vector<double>>(sensor + "_mount.xyz");
    if (xyz.size() != 3)
      throw Error(sensor + "_mount.xyz: needs 3 values [x, y, z] (got " + std::to_string(xyz.size()) + ")");
    return SensorMount{{xyz[0], xyz[1], xyz[2]}, p.get<double>(sensor + "_mount.tilt_deg") * M_PI / 180.0};
  };
  return {read("sonar"), read("camera")};
}

VehicleMounts load_vehicle_mounts(const std::string& path) {
  ParamSchema s;
  declare_vehicle_mounts(s);
  return vehicle_mounts(Params(s, load_param_file(path, "/vehicle_mounts"), path));
}

}  // namespace dockline
