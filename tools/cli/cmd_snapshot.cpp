// snapshot: one sample of a sonar or camera topic as a PNG a person can look at.
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/graph.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/reflect.hpp"
#include "dockline/topics.hpp"
#include "snapshot.hpp"

namespace dockline::cli {

cv::Point2d FanGeometry::at(double range, double azimuth) const {
  return {apex.x + range * scale * std::sin(azimuth), apex.y - range * scale * std::cos(azimuth)};
}

cv::Mat sonar_fan(const topics::m::SonarImage& s, int width, FanGeometry* geo) {
  const int nb = static_cast<int>(s.n_beams), nr = static_cast<int>(s.n_bins);
  const int bytes = s.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8    ? 1
                    : s.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT16 ? 2
                    : s.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT32 ? 4
                                                                                 : 0;
  if (bytes == 0) throw Error("sonar image of dtype " + std::to_string(s.dtype) + ": snapshot draws 8, 16 and 32-bit samples");
  if (nb < 2 || nr < 2 || s.data._length < static_cast<uint32_t>(nb * nr * bytes) ||
      s.beam_azimuths._length != s.n_beams || s.ranges._length != s.n_bins)
    throw Error("sonar image with inconsistent sizes (beams " + std::to_string(nb) + ", bins " + std::to_string(nr) +
                ", data " + std::to_string(s.data._length) + " bytes)");
  cv::Mat polar;
  if (bytes == 1) polar = cv::Mat(nr, nb, CV_8UC1, s.data._buffer);
  else if (bytes == 2) cv::Mat(nr, nb, CV_16UC1, s.data._buffer).convertTo(polar, CV_8U, 1.0 / 256);
  else cv::Mat(nr, nb, CV_32SC1, s.data._buffer).convertTo(polar, CV_8U, 1.0 / (1 << 24));
  const float* az = s.beam_azimuths._buffer;
  const float* rg = s.ranges._buffer;
  const double rmax = rg[nr - 1], a0 = az[0], a1 = az[nb - 1];
  const double half = std::max(std::abs(a0), std::abs(a1));
  // Apex at the bottom centre; forward is up, starboard (positive azimuth) to the right.
  const double scale = (width / 2.0 - 20) / (rmax * std::sin(std::min(half, M_PI / 2)));
  const int height = static_cast<int>(rmax * scale) + 60;
  const cv::Point2d apex(width / 2.0, height - 30.0);
  if (geo) *geo = {apex, scale};
  cv::Mat mapx(height, width, CV_32FC1), mapy(height, width, CV_32FC1);
  const double dr = (rg[nr - 1] - rg[0]) / (nr - 1);
  // The beam (fractional) at an azimuth, from the sonar's own table: a real sonar's beams
  // are not equally spaced.
  auto beam_at = [&](double a) {
    const float* it = std::upper_bound(az, az + nb, static_cast<float>(a));
    const int i = std::clamp(static_cast<int>(it - az) - 1, 0, nb - 2);
    return i + (a - az[i]) / std::max(1e-9, static_cast<double>(az[i + 1] - az[i]));
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      double fx = (x - apex.x) / scale, fy = (apex.y - y) / scale;
      double r = std::hypot(fx, fy), a = std::atan2(fx, fy);
      bool in = r >= rg[0] && r <= rmax && a >= a0 && a <= a1;
      mapx.at<float>(y, x) = in ? static_cast<float>(beam_at(a)) : -1.f;
      mapy.at<float>(y, x) = in ? static_cast<float>((r - rg[0]) / dr) : -1.f;
    }
  cv::Mat fan;
  cv::remap(polar, fan, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat out;
  cv::applyColorMap(fan, out, cv::COLORMAP_INFERNO);
  out.setTo(cv::Scalar(20, 20, 20), mapx < 0);
  // Range rings and bearing lines, as sonar operators read them (paper Fig. 22).
  const double step = rmax > 40 ? 10 : rmax > 15 ? 5 : rmax > 6 ? 2 : 1;
  const cv::Scalar grid(200, 200, 200);
  for (double r = step; r <= rmax + 1e-6; r += step) {
    cv::ellipse(out, apex, cv::Size(static_cast<int>(r * scale), static_cast<int>(r * scale)), -90,
                a0 * 180 / M_PI, a1 * 180 / M_PI, grid, 1, cv::LINE_AA);
    cv::Point2d p(apex.x + r * scale * std::sin(a1), apex.y - r * scale * std::cos(a1));
    cv::putText(out, std::to_string(static_cast<int>(r)) + " m", p + cv::Point2d(4, 0), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                grid, 1, cv::LINE_AA);
  }
  for (double deg = -180; deg <= 180; deg += 30) {
    double a = deg * M_PI / 180;
    if (a < a0 - 1e-6 || a > a1 + 1e-6) continue;
    cv::line(out, apex, apex + cv::Point2d(rmax * scale * std::sin(a), -rmax * scale * std::cos(a)), grid, 1,
             cv::LINE_AA);
  }
  char title[160];
  std::snprintf(title, sizeof title, "ping %llu  %d beams x %d bins  %.1f m  gain %.0f dB",
                (unsigned long long)s.ping_number, nb, nr, rmax, s.gain);
  cv::putText(out, title, {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, grid, 1, cv::LINE_AA);
  return out;
}

cv::Mat camera_picture(const topics::m::Image& im) {
  std::string enc = im.encoding ? im.encoding : "";
  const int w = static_cast<int>(im.width), h = static_cast<int>(im.height);
  if (w <= 0 || h <= 0 || im.step < im.width || im.data._length < static_cast<uint64_t>(im.step) * im.height)
    throw Error("camera image with inconsistent sizes (" + std::to_string(w) + "x" + std::to_string(h) + ", step " +
                std::to_string(im.step) + ", data " + std::to_string(im.data._length) + " bytes)");
  cv::Mat raw(h, w, CV_8UC1, im.data._buffer, im.step);
  cv::Mat out;
  if (enc == "mono8") out = raw.clone();
  else if (enc == "bayer_rggb8") cv::cvtColor(raw, out, cv::COLOR_BayerBG2BGR);  // OpenCV names Bayer by the 2nd row
  else if (enc == "bgr8" || enc == "rgb8") {
    cv::Mat c(h, w, CV_8UC3, im.data._buffer, im.step);
    if (enc == "rgb8") cv::cvtColor(c, out, cv::COLOR_RGB2BGR);
    else out = c.clone();
  } else
    throw Error("camera encoding '" + enc + "' is not supported by snapshot (mono8, bayer_rggb8, rgb8, bgr8)");
  return out;
}

int cmd_snapshot(Args a) {
  auto file = a.option("-o");
  double wait = a.number("--wait", 10, 0.1, 3600);
  // Sonar fans default to 1000 px wide; camera frames keep their size unless --width is given.
  int width = static_cast<int>(a.number("--width", 0, 0, 8000));
  a.no_more_options();
  if (!file || a.rest().size() != 1) throw Error("usage: dockline snapshot TOPIC -o FILE.png [--width PX] [--wait S]");
  const std::string topic = ros_topic_name(a.rest()[0]);
  init_runtime("snapshot");
  Graph g;
  auto w = g.wait_for_writer(topic, wait);
  if (!w) throw Error("no writer of " + topic + " seen within " + std::to_string(static_cast<int>(wait)) + " s");
  const auto* t = reflect::find_type(w->type);
  const bool sonar = w->type == "dockline_msgs::msg::dds_::SonarImage_";
  const bool camera = w->type == "dockline_msgs::msg::dds_::Image_";
  if (!t || !(sonar || camera))
    throw Error(topic + " has type " + w->type + "; snapshot draws SonarImage_ and Image_ topics");
  std::mutex m;
  std::condition_variable cv;
  std::shared_ptr<const void> got;
  Executor exec("snapshot", Runtime::get().clock());
  GenericSubscription s(topic, t->desc, reader_qos_for(*w), exec, [&](const std::shared_ptr<const void>& p) {
    std::lock_guard lk(m);
    if (!got) got = p;
    cv.notify_all();
  });
  exec.start_thread();
  std::unique_lock lk(m);
  cv.wait_for(lk, std::chrono::duration<double>(wait), [&] { return got != nullptr; });
  lk.unlock();
  exec.stop();
  if (!got) throw Error("no sample on " + topic + " within " + std::to_string(static_cast<int>(wait)) + " s");
  cv::Mat pic = sonar ? sonar_fan(*static_cast<const topics::m::SonarImage*>(got.get()), width ? width : 1000)
                      : camera_picture(*static_cast<const topics::m::Image*>(got.get()));
  if (camera && width && width < pic.cols)
    cv::resize(pic, pic, {width, pic.rows * width / pic.cols}, 0, 0, cv::INTER_AREA);
  if (!cv::imwrite(*file, pic)) throw Error("cannot write " + *file);
  std::printf("%s: %dx%d from %s\n", file->c_str(), pic.cols, pic.rows, topic.c_str());
  return 0;
}

}  // namespace dockline::cli
