// Our simulated GigE Vision camera read by the real camera driver through Aravis.
#include <catch2/catch.hpp>

#include <signal.h>

#include <atomic>
#include <mutex>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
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
