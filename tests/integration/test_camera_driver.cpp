// The camera driver against Aravis's own fake GigE Vision camera (arv-fake-gv-camera-0.8
// on 127.0.0.1: 2048 x 2048 sensor, Mono8 by default), real processes, real DDS.
// Every test holds the CameraLock while a camera or a driver runs: two cameras on one
// address confuse clients, and a driver would take another test's camera.
#include <catch2/catch.hpp>

#include <signal.h>

#include <atomic>
#include <filesystem>
#include <thread>
#include <map>
#include <mutex>

#include "aravis_camera.hpp"
#include "camera_calibration.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"
#include "frame_timing.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
using dockline::camera_driver::AravisCamera;
using Image = topics::m::Image;
using CameraInfo = topics::m::CameraInfo;
using Heartbeat = topics::m::Heartbeat;

namespace {

const std::string kAddress = "127.0.0.1";

class FakeCamera {
 public:
  FakeCamera() { start(); }
  ~FakeCamera() { kill(); }
  void start() {
    REQUIRE(AravisCamera::probe(kAddress, 0.2).has_value());  // nobody else serves there
    child_ = std::make_unique<Child>(std::vector<std::string>{"arv-fake-gv-camera-0.8", "-i", kAddress});
    REQUIRE(wait_until([] { return !AravisCamera::probe(kAddress, 0.2); }, 10));
  }
  void kill() {
    if (!child_) return;
    child_->signal(SIGKILL);
    child_->wait_exit(10);
    child_.reset();
  }

 private:
  std::unique_ptr<Child> child_;
};

std::string plugin_dir() {
  return (std::filesystem::path(dockline_bin()).parent_path().parent_path() / "lib" / "dockline").string();
}

std::unique_ptr<Child> run_driver(const std::string& ns, const std::vector<std::string>& params = {}) {
  std::vector<std::string> argv{
      dockline_bin(),       "run", "camera_driver::CameraDriver", "--name", "camera", "--ns", ns, "-p",
      "camera:=" + kAddress};
  for (auto& p : params) {
    argv.push_back("-p");
    argv.push_back(p);
  }
  return std::make_unique<Child>(argv, std::vector<std::string>{"DOCKLINE_PLUGIN_PATH=" + plugin_dir()});
}

// What arrived on camera/image and camera/info (metadata only: frames are megabytes).
class Frames {
 public:
  struct Img {
    int64_t stamp;
    uint64_t frame_count;
    uint32_t width, height, step;
    std::string encoding;
    std::size_t bytes;
    double exposure;
    uint32_t roi[4], binning[2];
  };
  struct Info {
    uint32_t width, height, roi[4], binning[2];
    double k[9];
    std::string model;
    std::size_t n_d;
  };

  explicit Frames(const std::string& ns)
      : exec_("frames", Runtime::get().clock()),
        img_("/" + ns + "/camera/image", topics::kCameraImage.qos, exec_,
             [this](const MsgPtr<Image>& m) {
               Img i{m->header.stamp_ns,
                     m->frame_count,
                     m->width,
                     m->height,
                     m->step,
                     std::string(get_string(m->encoding)),
                     m->data._length,
                     m->exposure,
                     {m->roi_offset_x, m->roi_offset_y, m->roi_width, m->roi_height},
                     {m->binning_x, m->binning_y}};
               std::lock_guard lk(m_);
               images_.push_back(i);
             }),
        info_("/" + ns + "/camera/info", topics::kCameraInfo.qos, exec_, [this](const MsgPtr<CameraInfo>& m) {
          Info i{m->width,
                 m->height,
                 {m->roi_offset_x, m->roi_offset_y, m->roi_width, m->roi_height},
                 {m->binning_x, m->binning_y},
                 {},
                 std::string(get_string(m->distortion_model)),
                 m->d._length};
          std::copy(m->k, m->k + 9, i.k);
          std::lock_guard lk(m_);
          infos_[m->header.stamp_ns] = i;
        }) {
    exec_.start_thread();
  }
  ~Frames() { exec_.stop(); }
  std::size_t count() {
    std::lock_guard lk(m_);
    return images_.size();
  }
  std::vector<Img> images() {
    std::lock_guard lk(m_);
    return images_;
  }
  std::optional<Info> info(int64_t stamp) {
    std::lock_guard lk(m_);
    auto it = infos_.find(stamp);
    return it == infos_.end() ? std::nullopt : std::optional<Info>(it->second);
  }

 private:
  Executor exec_;
  std::mutex m_;
  std::vector<Img> images_;
  std::map<int64_t, Info> infos_;
  Subscription<Image> img_;
  Subscription<CameraInfo> info_;
};

// Every heartbeat state of one node, in order.
class NodeStates {
 public:
  explicit NodeStates(std::string node)
      : node_(std::move(node)),
        exec_("states", Runtime::get().clock()),
        sub_(topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec_, [this](const MsgPtr<Heartbeat>& h) {
          if (get_string(h->node) != node_) return;
          std::lock_guard lk(m_);
          if (states_.empty() || states_.back().first != h->state || states_.back().second != get_string(h->reason))
            states_.emplace_back(h->state, std::string(get_string(h->reason)));
        }) {
    exec_.start_thread();
  }
  ~NodeStates() { exec_.stop(); }
  // The first state `s` seen since index `from` whose reason contains `text`.
  bool seen(uint8_t s, const std::string& text, std::size_t from = 0) {
    std::lock_guard lk(m_);
    for (std::size_t i = from; i < states_.size(); ++i)
      if (states_[i].first == s && states_[i].second.find(text) != std::string::npos) return true;
    return false;
  }
  bool now(uint8_t s) {
    std::lock_guard lk(m_);
    return !states_.empty() && states_.back().first == s;
  }
  std::size_t size() {
    std::lock_guard lk(m_);
    return states_.size();
  }

 private:
  std::string node_;
  Executor exec_;
  std::mutex m_;
  std::vector<std::pair<uint8_t, std::string>> states_;
  Subscription<Heartbeat> sub_;
};

constexpr uint8_t kConfiguring = dockline_msgs_msg_dds__Heartbeat__STATE_CONFIGURING;
constexpr uint8_t kActive = dockline_msgs_msg_dds__Heartbeat__STATE_ACTIVE;
constexpr uint8_t kError = dockline_msgs_msg_dds__Heartbeat__STATE_ERROR;

}  // namespace

TEST_CASE("full-sensor frames and their camera info arrive from the fake camera", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  const std::string ns = unique("cam");
  Frames frames(ns);
  auto drv = run_driver(ns, {"frame_rate:=10.0"});
  REQUIRE(wait_until([&] { return frames.count() >= 3; }, 20));
  auto imgs = frames.images();
  for (auto& i : imgs) {
    CHECK(i.width == 2048);  // width/height 0: the whole sensor
    CHECK(i.height == 2048);
    CHECK(i.encoding == "mono8");
    CHECK(i.step == 2048);
    CHECK(i.bytes == 2048u * 2048u);
    CHECK(i.binning[0] == 1);
    CHECK(i.roi[2] == 2048);
  }
  for (std::size_t n = 1; n < imgs.size(); ++n) CHECK(imgs[n].frame_count > imgs[n - 1].frame_count);
  // Info goes out first with the image's stamp; no calibration: zero intrinsics, sensor size.
  REQUIRE(wait_until([&] { return frames.info(imgs.back().stamp).has_value(); }, 5));
  auto info = frames.info(imgs.back().stamp);
  CHECK(info->width == 2048);
  CHECK(info->height == 2048);
  CHECK(info->k[0] == 0.0);
  CHECK(info->roi[2] == 2048);
  CHECK(info->roi[3] == 2048);
  drv->signal(SIGINT);
  CHECK(drv->wait_exit(10) == 0);
}

TEST_CASE("a smaller binned region is applied and reported in image and info", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  TempDir d;
  const std::string calib = d.write("calib.yaml", R"Y(%YAML:1.0
---
image_width: 2048
image_height: 2048
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1500., 0., 1024., 0., 1500., 1020., 0., 0., 1. ]
distortion_model: plumb_bob
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1, 0.01, 0., 0., 0. ]
)Y");
  const std::string ns = unique("roi");
  Frames frames(ns);
  auto drv = run_driver(ns, {"binning:=2", "width:=320", "height:=240", "offset_x:=16", "offset_y:=8",
                             "calibration_file:=" + calib, "frame_rate:=10.0"});
  REQUIRE(wait_until([&] { return frames.count() >= 2; }, 20));
  auto img = frames.images().back();
  CHECK(img.width == 320);
  CHECK(img.height == 240);
  CHECK(img.step == 320);
  CHECK(img.bytes == 320u * 240u);
  // ROI in unbinned sensor pixels, as sensor_msgs/CameraInfo
  CHECK(img.roi[0] == 32);
  CHECK(img.roi[1] == 16);
  CHECK(img.roi[2] == 640);
  CHECK(img.roi[3] == 480);
  CHECK(img.binning[0] == 2);
  CHECK(img.binning[1] == 2);
  REQUIRE(wait_until([&] { return frames.info(img.stamp).has_value(); }, 5));
  auto info = frames.info(img.stamp);
  CHECK(info->width == 2048);  // K refers to the full sensor
  CHECK(info->k[0] == 1500.0);
  CHECK(info->k[5] == 1020.0);
  CHECK(info->model == "plumb_bob");
  CHECK(info->n_d == 5);
  CHECK(info->roi[0] == 32);
  CHECK(info->roi[2] == 640);
  CHECK(info->binning[0] == 2);
  drv->signal(SIGINT);
  CHECK(drv->wait_exit(10) == 0);
}

TEST_CASE("hardware_roi moves the camera's own window to a fresh fusion/roi, and back to the sensor when it goes stale",
          "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  const std::string ns = unique("hwroi");
  Frames frames(ns);
  Publisher<topics::m::CameraRoi> roi_pub("/" + ns + "/fusion/roi", topics::kCameraRoi.qos);
  auto drv = run_driver(ns, {"frame_rate:=20.0", "hardware_roi:=true", "hardware_roi_margin:=0.25",
                             "hardware_roi_min:=64", "hardware_roi_max_age:=0.5"});
  REQUIRE(wait_until([&] { return frames.count() >= 3; }, 20));
  CHECK(frames.images().back().width == 2048);  // no ROI yet: the whole sensor
  // An odd-sized, odd-placed ROI (full-sensor pixels), fresh for 3 s.
  std::atomic<bool> publishing{true};
  std::thread pub([&] {
    while (publishing) {
      auto r = make_msg<topics::m::CameraRoi>();
      r->header.stamp_ns = Runtime::get().clock().now_ns();
      r->valid = true;
      r->x = 1001, r->y = 501, r->width = 301, r->height = 201;
      r->z_c = 20;
      roi_pub.publish(std::move(r));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const bool moved = wait_until([&] { return !frames.images().empty() && frames.images().back().width < 2048; }, 10);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  publishing = false;
  pub.join();
  REQUIRE(moved);
  auto img = frames.images().back();
  INFO(img.width << "x" << img.height << "+" << img.roi[0] << "+" << img.roi[1]);
  // The window holds the ROI grown by a quarter of its size on each side, and little more.
  CHECK(img.roi[0] <= 1001 - 75);
  CHECK(img.roi[1] <= 501 - 50);
  CHECK(img.roi[0] + img.roi[2] >= 1302 + 75);
  CHECK(img.roi[1] + img.roi[3] >= 702 + 50);
  CHECK(img.roi[2] <= 301 * 1.5 + 8);
  CHECK(img.roi[3] <= 201 * 1.5 + 8);
  CHECK(img.width == img.roi[2]);
  CHECK(img.bytes == std::size_t{img.width} * img.height);  // only the window crossed the wire
  // Camera info follows the window, frame by frame.
  REQUIRE(wait_until([&] { return frames.info(img.stamp).has_value(); }, 5));
  auto info = frames.info(img.stamp);
  CHECK(info->roi[0] == img.roi[0]);
  CHECK(info->roi[1] == img.roi[1]);
  CHECK(info->roi[2] == img.roi[2]);
  CHECK(info->roi[3] == img.roi[3]);
  // The ROI goes stale (0.5 s): the whole sensor again.
  REQUIRE(wait_until([&] { return frames.images().back().width == 2048; }, 10));
  auto back = frames.images().back();
  CHECK(back.height == 2048);
  CHECK(back.roi[0] == 0);
  CHECK(back.roi[2] == 2048);
  drv->signal(SIGINT);
  CHECK(drv->wait_exit(10) == 0);
}

TEST_CASE("frames resume after the camera is killed and restarted and ERROR is reported meanwhile", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  const std::string ns = unique("lost");
  Frames frames(ns);
  NodeStates states("/" + ns + "/camera");
  auto drv = run_driver(ns, {"width:=512", "height:=512", "frame_rate:=10.0"});
  REQUIRE(wait_until([&] { return frames.count() >= 3 && states.now(kActive); }, 20));
  const std::size_t mark = states.size();

  cam.kill();
  REQUIRE(wait_until([&] { return states.seen(kError, "camera 127.0.0.1 lost: no frames for", mark); }, 10));
  const std::size_t before = frames.count();

  cam.start();
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(wait_until([&] { return frames.count() > before; }, 10));
  const double resumed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(resumed_s < 5.0);
  REQUIRE(wait_until([&] { return states.now(kActive); }, 5));
  CHECK(drv->running());
  drv->signal(SIGINT);
  CHECK(drv->wait_exit(10) == 0);
}

TEST_CASE("the driver starts without a camera and waits in CONFIGURING until it comes", "[camera_driver]") {
  CameraLock lock;
  const std::string ns = unique("wait");
  Frames frames(ns);
  NodeStates states("/" + ns + "/camera");
  auto drv = run_driver(ns, {"width:=256", "height:=256", "reconnect_max_s:=1.0"});
  REQUIRE(wait_until([&] { return states.seen(kConfiguring, "waiting for camera 127.0.0.1: nothing listens"); }, 20));
  REQUIRE(drv->wait_for("nothing listens on GVCP port 127.0.0.1:3956 (retrying", 5));
  FakeCamera cam;
  REQUIRE(wait_until([&] { return frames.count() >= 1 && states.now(kActive); }, 10));
  CHECK(frames.images().back().width == 256);
  drv->signal(SIGINT);
  CHECK(drv->wait_exit(10) == 0);
}

TEST_CASE("a Bayer pixel format is published with its sensor_msgs encoding", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  for (const auto& [format, encoding] : std::vector<std::pair<std::string, std::string>>{
           {"BayerRG8", "bayer_rggb8"}, {"BayerBG8", "bayer_bggr8"}, {"BayerGB8", "bayer_gbrg8"}, {"BayerGR8", "bayer_grbg8"}}) {
    INFO(format);
    const std::string ns = unique("bayer");
    Frames frames(ns);
    auto drv = run_driver(ns, {"pixel_format:=" + format, "width:=320", "height:=240", "frame_rate:=10.0"});
    REQUIRE(wait_until([&] { return frames.count() >= 2; }, 20));
    auto img = frames.images().back();
    CHECK(img.encoding == encoding);
    CHECK(img.step == 320);  // one byte per pixel
    CHECK(img.bytes == 320u * 240u);
    drv->signal(SIGINT);
    CHECK(drv->wait_exit(10) == 0);
  }
}

TEST_CASE("a pixel format the camera does not offer refuses the start and names feature and value", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  auto drv = run_driver(unique("badpf"), {"pixel_format:=BGR8"});
  auto rc = drv->wait_exit(20);
  REQUIRE(rc);
  CHECK(*rc != 0);
  const std::string out = drv->output();
  INFO(out);
  CHECK(out.find("PixelFormat: value 'BGR8' is not supported by the camera (available: ") != std::string::npos);
  CHECK(out.find("Mono8") != std::string::npos);
}

TEST_CASE("a width beyond the sensor refuses the start with the camera's bounds", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  auto drv = run_driver(unique("badw"), {"width:=4096"});
  auto rc = drv->wait_exit(20);
  REQUIRE(rc);
  CHECK(*rc != 0);
  INFO(drv->output());
  CHECK(drv->output().find("camera 127.0.0.1: Width: value 4096 is outside the camera's bounds [1, 2048]") !=
        std::string::npos);
}

TEST_CASE("exposure changes at run time within the camera's bounds and is refused beyond", "[camera_driver]") {
  CameraLock lock;
  FakeCamera cam;
  const std::string ns = unique("exp");
  const std::string node = "/" + ns + "/camera";
  Frames frames(ns);
  auto drv = run_driver(ns, {"width:=256", "height:=256", "exposure_us:=5000.0", "frame_rate:=10.0"});
  REQUIRE(wait_until([&] { return frames.count() >= 1; }, 20));
  CHECK(frames.images().back().exposure == Approx(0.005));
  {
    Child set({dockline_bin(), "param", "set", node, "exposure_us", "2000"});
    REQUIRE(set.wait_exit(20) == 0);
  }
  REQUIRE(wait_until([&] { return frames.images().back().exposure == Approx(0.002); }, 5));
  {
    Child bad({dockline_bin(), "param", "set", node, "exposure_us", "20000000"});
    REQUIRE(bad.wait_exit(20) == 1);
    CHECK(bad.output().find("outside the bounds of camera 127.0.0.1") != std::string::npos);
  }
  drv->signal(SIGINT);
  CHECK(drv->wait_exit(10) == 0);
}

TEST_CASE("bringup/camera_only.launch.yaml runs the driver in its namespace", "[camera_driver][launch]") {
  CameraLock lock;
  FakeCamera cam;
  const std::string ns = unique("only");
  Frames frames(ns);
  // The fake camera is not the Manta the default calibration is for: none.
  Child l({dockline_bin(), "launch", source_dir() + "/bringup/camera_only.launch.yaml", "camera:=127.0.0.1",
           "ns:=" + ns, "calibration:="},
          {"DOCKLINE_PLUGIN_PATH=" + plugin_dir()});
  REQUIRE(wait_until([&] { return frames.count() >= 2; }, 20));
  CHECK(frames.images().back().exposure == Approx(0.008));  // from config/camera_driver.yaml
  CHECK(frames.images().back().encoding == "bayer_rggb8");  // BayerRG8, from the same file
  CHECK(l.output().find("/" + ns + "/camera_driver") != std::string::npos);
  l.signal(SIGINT);
  CHECK(l.wait_exit(15) == 0);
}

TEST_CASE("frame ids count on across the 16-bit wrap and reconnects", "[camera_driver][unit]") {
  camera_driver::FrameCounter c;
  CHECK(c.next(65534) == 65534);
  CHECK(c.next(65535) == 65535);
  CHECK(c.next(1) == 65536);  // GigE Vision 1.x ids skip 0
  CHECK(c.next(3) == 65538);  // a gap: frame 2 was lost
  c.reconnected();
  CHECK(c.next(65400) == 65539);
  CHECK(c.next(65401) == 65540);
}

TEST_CASE("camera time maps onto the clock along the lower envelope of the offset", "[camera_driver][unit]") {
  camera_driver::ClockOffsetFilter f(0.01);
  CHECK(f.map(1000, 5000) == 5000);                  // offset 4000 from the first frame
  CHECK(f.map(2000, 5500) == 5500);                  // a faster transfer: offset 3500 at once
  CHECK(f.map(3000, 8000) == 3000 + 3500 + 15);      // a slow one: 1 % of the 1500 ns step
  CHECK(f.map(10, 5'000'000'000) == 5'000'000'000);  // a jump over 1 s restarts
}

TEST_CASE("calibration files are read in OpenCV and ROS layouts and refused when malformed", "[camera_driver][unit]") {
  TempDir d;
  auto ros = camera_driver::load_calibration(d.write("ros.yaml", R"Y(image_width: 3384
image_height: 2710
camera_matrix: {rows: 3, cols: 3, data: [2400, 0, 1692, 0, 2400, 1355, 0, 0, 1]}
distortion_model: rational_polynomial
distortion_coefficients: {rows: 1, cols: 8, data: [0.1, 0.2, 0, 0, 0.3, 0.4, 0.5, 0.6]}
)Y"));
  CHECK(ros.width == 3384);
  CHECK(ros.k[2] == 1692.0);
  CHECK(ros.d.size() == 8);
  CHECK(ros.r[0] == 1.0);
  CHECK(ros.p[5] == 2400.0);  // [K | 0] without a projection matrix
  CHECK_THROWS_WITH(camera_driver::load_calibration(d.path() + "/missing.yaml"),
                    Catch::Contains("missing.yaml: calibration file not found"));
  CHECK_THROWS_WITH(camera_driver::load_calibration(d.write("bad.yaml", R"Y(image_width: 10
image_height: 10
camera_matrix: {rows: 3, cols: 3, data: [1, 0, 5, 0, 1, 5, 0, 0, 1]}
distortion_coefficients: {rows: 1, cols: 3, data: [0, 0, 0]}
)Y")),
                    Catch::Contains("plumb_bob needs 5 distortion coefficients, got 3"));
}
