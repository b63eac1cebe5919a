#pragma once
// Pictures of sensor messages (also used by the plotting commands).
#include <opencv2/core.hpp>

#include "dockline/topics.hpp"

namespace dockline::cli {
// A sonar ping as a fan-shaped Cartesian picture with range rings and bearing lines.
cv::Mat sonar_fan(const topics::m::SonarImage& s, int width);
// A camera frame as BGR or grey (debayered when needed).
cv::Mat camera_picture(const topics::m::Image& im);
}  // namespace dockline::cli
