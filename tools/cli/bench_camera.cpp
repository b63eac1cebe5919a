// bench camera: frames and bytes per second from the simulated GigE Vision camera at full
// resolution (3384 x 2710, Mono8) through Aravis and the real camera driver, free-running,
// first with the whole sensor, then with a fusion/roi the driver turns into the camera's
// own window (hardware_roi): only the window crosses the wire. Two processes besides this
// one (sim::SimCamera on 127.0.0.1 and camera_driver::CameraDriver); no other camera may
// serve on 127.0.0.1 meanwhile.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/bringup/launch.hpp"
#include "dockline/bringup/spawn.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"

namespace dockline::cli {

namespace {

namespace m = topics::m;

struct Count {
  std::mutex mu;
  uint64_t frames = 0, bytes = 0;
  uint32_t width = 0, height = 0;
};

double now_s() { return static_cast<double>(Clock::steady_ns()) * 1e-9; }

}  // namespace

int bench_camera(Args& a) {
  const double duration = a.number("--duration", 6, 1, 600);
  const double rate = a.number("--frame-rate", 60, 1, 1000);
  const auto roi_w = static_cast<uint32_t>(a.number("--roi-width", 800, 16, 3384));
  const auto roi_h = static_cast<uint32_t>(a.number("--roi-height", 600, 16, 2710));
  a.no_more_options();
  init_runtime("bench camera");
  const std::string share = bringup::share_dir();
  const std::string ns = "bench_cam_" + std::to_string(getpid());
  auto start = [&](std::vector<std::string> argv) {
    bringup::SpawnOptions so;
    so.argv = std::move(argv);
    so.out = so.err = bringup::Stream::File;
    so.out_file = so.err_file = "/dev/null";
    so.die_with_parent = true;
    return bringup::spawn(so).pid;
  };
  const pid_t cam = start({self_exe(), "run", "sim::SimCamera", "--name", "camera", "--ns", ns + "_sim", "--params-file",
                           share + "/config/vehicle.yaml", "-p", "scenario:=" + share + "/config/scenarios/default.yaml",
                           "-p", "calibration_file:=" + share + "/config/calibration/manta_g917.yaml"});
  const pid_t drv = start({self_exe(), "run", "camera_driver::CameraDriver", "--name", "camera_driver", "--ns", ns, "-p",
                           "camera:=127.0.0.1", "-p", "pixel_format:=Mono8", "-p", "frame_rate:=" + fmt("%g", rate),
                           "-p", "packet_size:=16384", "-p", "hardware_roi:=true", "-p", "hardware_roi_margin:=0.0",
                           "-p", "hardware_roi_min:=16", "-p", "buffers:=8"});
  auto stop = [&] {
    for (pid_t p : {drv, cam}) kill(p, SIGTERM);
    for (pid_t p : {drv, cam}) waitpid(p, nullptr, 0);
  };
  Count c;
  Executor exec("bench-camera", Runtime::get().clock());
  Subscription<m::Image> sub(topic_in(ns, topics::kCameraImage), topics::kCameraImage.qos, exec,
                             [&](const MsgPtr<m::Image>& im) {
                               std::lock_guard lk(c.mu);
                               ++c.frames;
                               c.bytes += im->data._length;
                               c.width = im->width, c.height = im->height;
                             });
  Publisher<m::CameraRoi> roi_pub(topic_in(ns, topics::kCameraRoi), topics::kCameraRoi.qos);
  exec.start_thread();
  auto snapshot = [&] {
    std::lock_guard lk(c.mu);
    return std::make_tuple(c.frames, c.bytes, c.width, c.height);
  };
  auto wait_for = [&](auto pred, double timeout) {
    for (double t0 = now_s(); now_s() - t0 < timeout;) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  };
  auto measure = [&](double seconds) {
    auto [f0, b0, w0, h0] = snapshot();
    const double t0 = now_s();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    auto [f1, b1, w1, h1] = snapshot();
    const double dt = now_s() - t0;
    return std::make_pair(static_cast<double>(f1 - f0) / dt, static_cast<double>(b1 - b0) / dt / 1e6);
  };
  try {
    if (!wait_for([&] { return std::get<0>(snapshot()) >= 3; }, 40))
      throw Error("bench camera: no frames from the simulated camera within 40 s (is another camera serving on 127.0.0.1?)");
    const auto [full_fps, full_mbps] = measure(duration);
    const auto [f, b, full_w, full_h] = snapshot();
    // The ROI: centred on the sensor, refreshed at 20 Hz so it never goes stale.
    std::atomic<bool> publishing{true};
    std::thread pub([&] {
      while (publishing) {
        auto r = make_msg<m::CameraRoi>();
        r->header.stamp_ns = Runtime::get().clock().now_ns();
        r->valid = true;
        r->x = (full_w - roi_w) / 2, r->y = (full_h - roi_h) / 2, r->width = roi_w, r->height = roi_h;
        r->z_c = 20.0;
        roi_pub.publish(std::move(r));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
    const bool windowed = wait_for([&] { return std::get<2>(snapshot()) < full_w; }, 10);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const auto [roi_fps, roi_mbps] = measure(duration);
    const auto [f2, b2, w2, h2] = snapshot();
    publishing = false;
    pub.join();
    exec.stop();
    stop();
    if (!windowed) throw Error("bench camera: the driver never moved the camera's window to the ROI");
    std::printf("bench-camera full=%ux%u full_fps=%.2f full_MBps=%.1f roi=%ux%u roi_fps=%.2f roi_MBps=%.1f "
                "frame_rate_requested=%g\n",
                full_w, full_h, full_fps, full_mbps, w2, h2, roi_fps, roi_mbps, rate);
    (void)f, (void)b, (void)f2, (void)b2;
  } catch (...) {
    exec.stop();
    stop();
    throw;
  }
  return 0;
}

}  // namespace dockline::cli
