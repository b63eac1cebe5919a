// Our simulated GigE Vision camera read by the real camera driver through Aravis.
#include <catch2/catch.hpp>

#include <signal.h>

#include <atomic>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
namespace m = topics::m;

namespace {

// Stands in for the simulator: the vehicle 2 m in front of the component, facing it.
class Truth {
 public:
  Truth() : pub_(topics::kGroundTruth.name, topics::kGroundTruth.qos) {
    thread_ = std::thread([this] {
      while (!stop_) {
        auto g = make_msg<m::GroundTruth>();
        set_string(g->header.frame_id, "ned");
        g->vehicle_position[0] = -2.95;  // camera 0.95 m ahead of the vehicle's centre
        g->vehicle_position[2] = 2.5;
        g->dock_position[2] = 2.5;
        g->platform_position[2] = 0;
        pub_.publish(std::move(g));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  ~Truth() {
    stop_ = true;
    thread_.join();
  }

 private:
  Publisher<m::GroundTruth> pub_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The newest frame a camera driver in namespace `ns` published.
class LastImage {
 public:
  explicit LastImage(const std::string& ns)
      : exec_("frames", Runtime::get().clock()),
        sub_("/" + ns + "/camera/image", topics::kCameraImage.qos, exec_, [this](const MsgPtr<m::Image>& im) {
          std::lock_guard lk(m_);
          last_ = im;
          ++n_;
        }) {
    exec_.start_thread();
  }
  ~LastImage() { exec_.stop(); }
  int count() {
    std::lock_guard lk(m_);
    return n_;
  }
  std::shared_ptr<const m::Image> last() {
    std::lock_guard lk(m_);
    return last_;
  }

 private:
  Executor exec_;
  std::mutex m_;
  std::shared_ptr<const m::Image> last_;
  int n_ = 0;
  Subscription<m::Image> sub_;
};

// What the camera model renders, in colour, for Truth's poses (another frame's noise and
// sun glints), and where the component is in it.
struct DirectRender {
  cv::Mat bgr;
  cv::Point2d component;
};
DirectRender direct_render() {
  const auto sc = sim::load_scenario(source_dir() + "/config/scenarios/default.yaml");
  const auto mounts = load_vehicle_mounts(source_dir() + "/config/vehicle.yaml");
  const DockGeometry g;
  sim::CameraModel model(sim::CameraIntrinsics::load(source_dir() + "/config/calibration/manta_g917.yaml"), g,
                         sim::camera_seed(sc));
  sim::WorldPoses w;
  w.vehicle_p = {-2.95, 0, 2.5};
  w.component_p = {0, 0, 2.5};
  const auto scene = sim::build_camera_scene(sc, g, w, mounts.camera);
  DirectRender r;
  model.project(scene.T_cam_comp.translation(), r.component);
  cv::Mat raw;
  model.render(scene, 1000, raw, true);
  cv::cvtColor(raw, r.bgr, cv::COLOR_BayerBG2BGR);  // RGGB
  return r;
}

std::unique_ptr<Child> sim_camera() {
  return std::make_unique<Child>(std::vector<std::string>{dockline_bin(), "run", "sim::SimCamera", "--ns", "sim",
                "--params-file", source_dir() + "/config/vehicle.yaml", "-p",
                "scenario:=" + source_dir() + "/config/scenarios/default.yaml", "-p",
                "calibration_file:=" + source_dir() + "/config/calibration/manta_g917.yaml", "-p", "render_rate:=4.0"},
                                 product_plugin_env());
}
}  // namespace

TEST_CASE("the camera driver reads full 3384 x 2710 frames from our simulated camera, and again after it restarts",
          "[sim_camera][camera_driver]") {
  CameraLock lock;
  Truth truth;
  auto cam = sim_camera();
  REQUIRE(cam->wait_for("serving GigE Vision camera", 20));
  std::string ns = unique("cam");
  Child driver({dockline_bin(), "run", "camera_driver::CameraDriver", "--ns", ns, "-p", "camera:=127.0.0.1", "-p",
                "frame_rate:=4.0", "-p", "calibration_file:=" + source_dir() + "/config/calibration/manta_g917.yaml"},
               product_plugin_env());
  Executor e("frames", Runtime::get().clock());
  std::mutex mx;
  std::shared_ptr<const m::Image> last;
  std::shared_ptr<const m::CameraInfo> info;
  std::atomic<int> frames{0};
  Subscription<m::Image> s("/" + ns + "/camera/image", topics::kCameraImage.qos, e, [&](const MsgPtr<m::Image>& im) {
    std::lock_guard lk(mx);
    last = im;
    ++frames;
  });
  Subscription<m::CameraInfo> i("/" + ns + "/camera/info", topics::kCameraInfo.qos, e,
                                [&](const MsgPtr<m::CameraInfo>& ci) {
                                  std::lock_guard lk(mx);
                                  info = ci;
                                });
  e.start_thread();
  REQUIRE(wait_until([&] { return frames >= 3; }, 30));
  {
    std::lock_guard lk(mx);
    CHECK(last->width == 3384);
    CHECK(last->height == 2710);
    CHECK(std::string(last->encoding) == "mono8");
    CHECK(last->step == 3384);
    CHECK(last->data._length == 9170640u);
    // The rendering arrived, not an empty buffer: the lit component makes bright pixels.
    uint8_t mx_px = 0;
    for (uint32_t k = 0; k < last->data._length; k += 7) mx_px = std::max(mx_px, last->data._buffer[k]);
    CHECK(mx_px > 200);
    REQUIRE(info);
    CHECK(info->k[0] == Approx(1630.0));
  }
  // The camera vanishes (SIGKILL) and comes back: frames resume within 5 s of the restart.
  cam->signal(SIGKILL);
  cam->wait_exit(10);
  cam.reset();
  int before = frames;
  cam = sim_camera();
  REQUIRE(cam->wait_for("serving GigE Vision camera", 20));
  auto restarted = Clock::steady_ns();
  REQUIRE(wait_until([&] { return frames >= before + 2; }, 15));
  double resumed_s = static_cast<double>(Clock::steady_ns() - restarted) * 1e-9;
  INFO("frames resumed " << resumed_s << " s after the camera restarted");
  CHECK(resumed_s < 5.0);
  e.stop();
}

TEST_CASE("a client that sets BayerRG8 gets the colour mosaic in phase with odd offsets and with binning 2",
          "[sim_camera][camera_driver]") {
  CameraLock lock;
  Truth truth;
  auto cam = sim_camera();
  REQUIRE(cam->wait_for("serving GigE Vision camera", 20));
  const DirectRender reference = direct_render();
  // The component's neighbourhood (glints elsewhere wander from frame to frame).
  const cv::Rect near_dock(cv::Point(reference.component) - cv::Point(250, 250), cv::Size(500, 500));
  struct Case {
    const char* what;
    int binning, width, height, offset_x, offset_y;  // as the driver's parameters (output pixels)
  };
  for (const Case& k : {Case{"full frame", 1, 0, 0, 0, 0}, Case{"region at odd offsets", 1, 801, 901, 1301, 901},
                        Case{"binning 2 at odd offsets", 2, 800, 600, 451, 301}}) {
    INFO(k.what);
    const std::string ns = unique("bayer");
    LastImage frames(ns);
    Child driver({dockline_bin(), "run", "camera_driver::CameraDriver", "--ns", ns, "-p", "camera:=127.0.0.1", "-p",
                  "frame_rate:=4.0", "-p", "pixel_format:=BayerRG8", "-p", "binning:=" + std::to_string(k.binning),
                  "-p", "width:=" + std::to_string(k.width), "-p", "height:=" + std::to_string(k.height), "-p",
                  "offset_x:=" + std::to_string(k.offset_x), "-p", "offset_y:=" + std::to_string(k.offset_y)},
                 product_plugin_env());
    // Frames rendered before the client chose its format are grey: wait for a few more.
    REQUIRE(wait_until([&] { return frames.count() >= 4; }, 30));
    REQUIRE(cam->wait_for("serving BayerRG8 (colour", 5));
    auto im = frames.last();
    REQUIRE(std::string(im->encoding) == "bayer_rggb8");
    REQUIRE(im->step == im->width);
    REQUIRE(im->data._length == static_cast<uint64_t>(im->width) * im->height);
    // The sensor region this image covers, as the driver reports it.
    const cv::Rect region(static_cast<int>(im->roi_offset_x), static_cast<int>(im->roi_offset_y),
                          static_cast<int>(im->roi_width), static_cast<int>(im->roi_height));
    CHECK(region.x == k.offset_x * k.binning);
    CHECK(region.y == k.offset_y * k.binning);
    CHECK(im->binning_x == static_cast<uint32_t>(k.binning));
    cv::Mat got;
    cv::cvtColor(cv::Mat(static_cast<int>(im->height), static_cast<int>(im->width), CV_8UC1, im->data._buffer,
                         im->step),
                 got, cv::COLOR_BayerBG2BGR);
    cv::Mat want = reference.bgr(region);
    if (k.binning > 1) cv::resize(want, want, got.size(), 0, 0, cv::INTER_AREA);
    REQUIRE(want.size() == got.size());
    // The same colours everywhere (noise differs: another frame); a mosaic out of phase
    // would swap red with green or blue in the blue-green water (tens of DN).
    const cv::Rect inner(4, 4, got.cols - 8, got.rows - 8);  // debayering's borders aside
    cv::Mat diff;
    cv::absdiff(got(inner), want(inner), diff);
    const cv::Scalar mad = cv::mean(diff);
    INFO("mean |received - direct render| B " << mad[0] << " G " << mad[1] << " R " << mad[2] << " DN");
    for (int ch = 0; ch < 3; ++ch) CHECK(mad[ch] < 4.0);
    // The LED pixels (those of the direct render in the detector's HSV window: the lit
    // enclosure) come out with the LEDs' hue.
    cv::Mat hsv_want, hsv_got, led, passed;
    cv::cvtColor(want, hsv_want, cv::COLOR_BGR2HSV);
    cv::cvtColor(got, hsv_got, cv::COLOR_BGR2HSV);
    const cv::Scalar lo(70, 50, 240), hi(100, 255, 255);  // camera_detector's default h/s/v bounds
    cv::inRange(hsv_want, lo, hi, led);
    cv::Mat dock(led.size(), CV_8UC1, cv::Scalar(0));  // near_dock in this image's pixels
    const double s = 1.0 / k.binning;
    const cv::Rect nd = near_dock - region.tl();
    const cv::Rect nd_here(static_cast<int>(nd.x * s), static_cast<int>(nd.y * s), static_cast<int>(nd.width * s),
                           static_cast<int>(nd.height * s));
    dock(nd_here & cv::Rect(0, 0, led.cols, led.rows)) = 255;
    led &= dock;
    cv::erode(led, led, cv::Mat());  // not the blob's rim, where debayering blends
    const int n = cv::countNonZero(led);
    REQUIRE(n > 1000 / (k.binning * k.binning));
    cv::inRange(hsv_got, lo, hi, passed);
    const double kept = cv::countNonZero(passed & led) / static_cast<double>(n);
    const cv::Scalar mean = cv::mean(hsv_got, led);
    INFO(n << " LED pixels, " << kept * 100 << " % pass in the received frame; their mean H " << mean[0] << " S "
           << mean[1] << " V " << mean[2]);
    CHECK(kept > 0.9);
    CHECK(mean[0] == Approx(cv::mean(hsv_want, led)[0]).margin(3));
    driver.signal(SIGINT);
    CHECK(driver.wait_exit(15) == 0);
  }
}

TEST_CASE("the camera detector finds the LED on the driver's bayer_rggb8 frames of the simulated camera",
          "[sim_camera][camera_driver][camera_detector]") {
  CameraLock lock;
  Truth truth;
  auto cam = sim_camera();
  REQUIRE(cam->wait_for("serving GigE Vision camera", 20));
  const cv::Point2d dock = direct_render().component;
  const std::string ns = unique("hsv");
  Executor e("leds", Runtime::get().clock());
  std::mutex mx;
  std::shared_ptr<const m::LedDetections> last;
  std::atomic<int> n{0};
  Subscription<m::LedDetections> s("/" + ns + "/camera/leds", topics::kLedDetections.qos, e,
                                   [&](const MsgPtr<m::LedDetections>& d) {
                                     std::lock_guard lk(mx);
                                     last = d;
                                     ++n;
                                   });
  e.start_thread();
  Child detector({dockline_bin(), "run", "camera_detector::CameraDetector", "--ns", ns, "-p", "use_roi:=false", "-p",
                  "aruco:=false"},
                 product_plugin_env());
  Child driver({dockline_bin(), "run", "camera_driver::CameraDriver", "--ns", ns, "-p", "camera:=127.0.0.1", "-p",
                "frame_rate:=4.0", "-p", "pixel_format:=BayerRG8", "-p",
                "calibration_file:=" + source_dir() + "/config/calibration/manta_g917.yaml"},
               product_plugin_env());
  REQUIRE(wait_until([&] { return n >= 4; }, 40));
  {
    std::lock_guard lk(mx);
    REQUIRE(last->detections._length > 0);
    // Some blob on the lit enclosure (0.15 x 0.40 m at 2 m: about 120 x 330 px); sun glints may rank higher.
    bool on_dock = false;
    for (uint32_t i = 0; i < last->detections._length; ++i) {
      const auto& d = last->detections._buffer[i];
      on_dock |= std::abs(d.u - dock.x) < 60 && std::abs(d.v - dock.y) < 165;
    }
    CHECK(on_dock);
  }
  CHECK(detector.output().find("dropped") == std::string::npos);
  driver.signal(SIGINT);
  detector.signal(SIGINT);
  CHECK(driver.wait_exit(15) == 0);
  CHECK(detector.wait_exit(15) == 0);
  e.stop();
}
