#pragma once
// Pictures of sensor messages (also used by the plotting commands).
#include <opencv2/core.hpp>

#include "dockline/topics.hpp"

namespace dockline::cli {
// Where a fan picture puts the sonar: the apex (the sonar) and pixels per metre.
struct FanGeometry {
  cv::Point2d apex;
  double scale = 1;  // [px/m]
  // Pixel of a point at `range` [m] and `azimuth` [rad] (forward up, starboard right).
  cv::Point2d at(double range, double azimuth) const;
};
// A sonar ping as a fan-shaped Cartesian picture with range rings and bearing lines;
// `geo` (when given) receives the geometry, to draw detections on top.
cv::Mat sonar_fan(const topics::m::SonarImage& s, int width, FanGeometry* geo = nullptr);
// A camera frame as BGR or grey (debayered when needed).
cv::Mat camera_picture(const topics::m::Image& im);
}  // namespace dockline::cli
