// sim::SimCamera: a GigE Vision camera on the loopback interface, built with
// libaravis's fake-camera classes, serving frames the camera model renders from the
// simulator's world. The real camera driver reads it unchanged over GigE Vision.
#include <arv.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "dockline/core/component.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/topics.hpp"
#include "truth_component.hpp"

namespace dockline::sim {

namespace m = topics::m;

class SimCamera : public Component {
 public:
  static ParamSchema schema() {
    ParamSchema s;
    declare_vehicle_mounts(s);  // config/vehicle.yaml: renders from where the camera sits
    return s
        .add_string("scenario", std::nullopt, "the scenario file the simulator runs").read_only()
        .add_string("calibration_file", std::nullopt, "OpenCV calibration YAML (config/calibration/manta_g917.yaml)")
        .read_only()
        .add_string("interface", "lo", "network interface the camera serves on (only 'lo' in SIL)")
        .choices({"lo"})
        .read_only()
        .add_string("serial", "DL-SIM-FLC", "serial number the camera reports (at most 15 characters)").read_only()
        .add_double("render_rate", 4.0, "Hz", "frames rendered per simulated second").range(0.1, 60)
        .add_double("led_intensity", 1.0, "-", "guiding LEDs and marker backlight").range(0, 5)
        .add_int("seed", 0, "", "noise seed (0: the scenario's)").range(0, 1e15).read_only();
  }

  explicit SimCamera(Context& ctx)
      : ctx_(ctx),
        sc_(sim::load_scenario(ctx.params().get<std::string>("scenario"))),
        in_(sim::CameraIntrinsics::load(ctx.params().get<std::string>("calibration_file"))),
        model_(in_, geom_, seed(ctx)) {
    mount_ = vehicle_mounts(ctx.params()).camera;
    frame_ = cv::Mat(in_.height, in_.width, CV_8UC1, cv::Scalar(0));
    if (ctx.params().get<std::string>("serial").size() > 15)
      throw Error("serial '" + ctx.params().get<std::string>("serial") + "' is longer than GigE Vision's 15 characters");
    gv_ = arv_gv_fake_camera_new(ctx.params().get<std::string>("interface").c_str(),
                                 ctx.params().get<std::string>("serial").c_str());
    if (!gv_ || !arv_gv_fake_camera_is_running(gv_) || !arv_gv_fake_camera_get_fake_camera(gv_)) {
      if (gv_) g_object_unref(gv_);
      throw Error("cannot serve a GigE Vision camera on interface '" + ctx.params().get<std::string>("interface") +
                  "' (is another camera already serving there?)");
    }
    ArvFakeCamera* cam = arv_gv_fake_camera_get_fake_camera(gv_);
    // The sensor's full size before any client connects (Manta G-917: 3384 x 2710).
    arv_fake_camera_write_register(cam, ARV_FAKE_CAMERA_REGISTER_SENSOR_WIDTH, static_cast<guint32>(in_.width));
    arv_fake_camera_write_register(cam, ARV_FAKE_CAMERA_REGISTER_SENSOR_HEIGHT, static_cast<guint32>(in_.height));
    arv_fake_camera_write_register(cam, ARV_FAKE_CAMERA_REGISTER_WIDTH, static_cast<guint32>(in_.width));
    arv_fake_camera_write_register(cam, ARV_FAKE_CAMERA_REGISTER_HEIGHT, static_cast<guint32>(in_.height));
    arv_fake_camera_set_fill_pattern(cam, &SimCamera::fill, this);
    ctx.subscribe(topics::kGroundTruth, [this](const MsgPtr<m::GroundTruth>& g) {
      std::lock_guard lk(pose_m_);
      truth_ = g;
    });
    timer_ = ctx.timer(1.0 / ctx.params().get<double>("render_rate"), [this] { render(); });
    ctx.log().info("serving GigE Vision camera {} on {} ({}x{} Mono8)", ctx.params().get<std::string>("serial"),
                   ctx.params().get<std::string>("interface"), in_.width, in_.height);
  }

  ~SimCamera() override {
    if (gv_) {
      arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(gv_), nullptr, nullptr);
      g_object_unref(gv_);
    }
  }

 private:
  static uint64_t seed(Context& ctx) {
    auto s = static_cast<uint64_t>(ctx.params().get<int64_t>("seed"));
    return s ? s : sim::camera_seed(sim::load_scenario(ctx.params().get<std::string>("scenario")));
  }

  void render() {
    std::shared_ptr<const m::GroundTruth> g;
    {
      std::lock_guard lk(pose_m_);
      g = truth_;
    }
    if (!g) return;
    const sim::WorldPoses w = sim::poses_from_truth(*g);
    auto scene = sim::build_camera_scene(sc_, geom_, w, mount_);
    scene.env.led_intensity = ctx_.params().get<double>("led_intensity");
    model_.render(scene, n_++, back_);
    std::lock_guard lk(frame_m_);
    std::swap(frame_, back_);
  }

  // Called by Aravis (its streaming thread) for every frame it sends: the newest rendering,
  // cut to the ROI and binning the client configured.
  static void fill(ArvBuffer* buffer, void* self, guint32, guint32, ArvPixelFormat pixel_format) {
    auto* me = static_cast<SimCamera*>(self);
    ArvFakeCamera* cam = arv_gv_fake_camera_get_fake_camera(me->gv_);
    guint32 ox = 0, oy = 0, bx = 1, by = 1;
    arv_fake_camera_read_register(cam, ARV_FAKE_CAMERA_REGISTER_X_OFFSET, &ox);
    arv_fake_camera_read_register(cam, ARV_FAKE_CAMERA_REGISTER_Y_OFFSET, &oy);
    arv_fake_camera_read_register(cam, ARV_FAKE_CAMERA_REGISTER_BINNING_HORIZONTAL, &bx);
    arv_fake_camera_read_register(cam, ARV_FAKE_CAMERA_REGISTER_BINNING_VERTICAL, &by);
    const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
    size_t size = 0;
    auto* data = static_cast<uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &size)));
    if (!data || w <= 0 || h <= 0) return;
    const int bpp = pixel_format == ARV_PIXEL_FORMAT_MONO_16 ? 2 : 1;
    std::lock_guard lk(me->frame_m_);
    const cv::Mat& f = me->frame_;
    bx = std::max<guint32>(1, bx), by = std::max<guint32>(1, by);
    cv::Rect roi(static_cast<int>(ox), static_cast<int>(oy), w * static_cast<int>(bx), h * static_cast<int>(by));
    roi &= cv::Rect(0, 0, f.cols, f.rows);
    cv::Mat out(h, w, CV_8UC1, data);
    out.setTo(0);
    if (roi.area() == 0) return;
    cv::Mat src = f(roi);
    if (bx > 1 || by > 1) cv::resize(src, src, {std::max(1, roi.width / static_cast<int>(bx)), std::max(1, roi.height / static_cast<int>(by))}, 0, 0, cv::INTER_AREA);
    src.copyTo(out(cv::Rect(0, 0, std::min(w, src.cols), std::min(h, src.rows))));
    if (bpp == 2) {
      // Mono16: widen in place from the end.
      for (int i = w * h - 1; i >= 0; --i) reinterpret_cast<uint16_t*>(data)[i] = static_cast<uint16_t>(data[i] << 8);
    }
  }

  Context& ctx_;
  sim::Scenario sc_;
  DockGeometry geom_;
  sim::CameraIntrinsics in_;
  sim::CameraModel model_;
  SensorMount mount_;
  ArvGvFakeCamera* gv_ = nullptr;
  std::mutex pose_m_, frame_m_;
  std::shared_ptr<const m::GroundTruth> truth_;
  cv::Mat frame_, back_;
  uint64_t n_ = 0;
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::sim

DOCKLINE_REGISTER_COMPONENT(dockline::sim::SimCamera, "sim::SimCamera",
                            "simulated GigE Vision camera on loopback serving rendered frames of the SIL world")
