// sim::SimCamera: a GigE Vision camera on the loopback interface, built with
// libaravis's fake-camera classes, serving frames the camera model renders from the
// simulator's world. The real camera driver reads it unchanged over GigE Vision.
// It serves the PixelFormat the client sets: Mono8 and Mono16 (grey), or BayerRG8,
// BayerBG8, BayerGB8, BayerGR8 (a colour rendering as the mosaic that format names,
// in phase with the client's region); RGB8, which Aravis's fake camera also lists, is
// refused (black frames and an error in the log).
#include <net/if.h>

#include <arv.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>

#include <opencv2/imgproc.hpp>

#include "dockline/core/component.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/topics.hpp"
#include "truth_component.hpp"

namespace dockline::sim {

namespace m = topics::m;

namespace {

// A Bayer format's 2x2 cell: the BGR channel (0 B, 1 G, 2 R) at [y & 1][x & 1].
using BayerCell = std::array<std::array<int, 2>, 2>;
constexpr BayerCell kRggb{{{2, 1}, {1, 0}}};  // the camera model's mosaic, from sensor pixel (0, 0)

std::optional<BayerCell> bayer_cell(guint32 pf) {
  switch (pf) {
    case ARV_PIXEL_FORMAT_BAYER_RG_8:
      return kRggb;
    case ARV_PIXEL_FORMAT_BAYER_BG_8:
      return BayerCell{{{0, 1}, {1, 2}}};
    case ARV_PIXEL_FORMAT_BAYER_GR_8:
      return BayerCell{{{1, 2}, {0, 1}}};
    case ARV_PIXEL_FORMAT_BAYER_GB_8:
      return BayerCell{{{1, 0}, {2, 1}}};
    default:
      return std::nullopt;
  }
}

std::string format_name(guint32 pf) {
  switch (pf) {
    case ARV_PIXEL_FORMAT_MONO_8:
      return "Mono8";
    case ARV_PIXEL_FORMAT_MONO_16:
      return "Mono16";
    case ARV_PIXEL_FORMAT_BAYER_RG_8:
      return "BayerRG8";
    case ARV_PIXEL_FORMAT_BAYER_BG_8:
      return "BayerBG8";
    case ARV_PIXEL_FORMAT_BAYER_GR_8:
      return "BayerGR8";
    case ARV_PIXEL_FORMAT_BAYER_GB_8:
      return "BayerGB8";
    case ARV_PIXEL_FORMAT_RGB_8_PACKED:
      return "RGB8";
    default: {
      char b[16];
      std::snprintf(b, sizeof b, "0x%08x", pf);
      return b;
    }
  }
}

bool served(guint32 pf) { return pf == ARV_PIXEL_FORMAT_MONO_8 || pf == ARV_PIXEL_FORMAT_MONO_16 || bayer_cell(pf); }

}  // namespace

class SimCamera : public Component {
 public:
  static ParamSchema schema() {
    ParamSchema s;
    declare_vehicle_mounts(s);  // config/vehicle.yaml: renders from where the camera sits
    return s
        .add_string("scenario", std::nullopt, "the scenario file the simulator runs").read_only()
        .add_string("calibration_file", std::nullopt, "OpenCV calibration YAML (config/calibration/manta_g917.yaml)")
        .read_only()
        .add_string("interface", "lo",
                    "network interface the camera serves on: lo in SIL on one host; across hosts the vehicle's "
                    "cable network (docker/compose.yaml), never one that leaves the test")
        .read_only()
        .add_string("serial", "DL-SIM-FLC", "serial number the camera reports (at most 15 characters)").read_only()
        .add_double("render_rate", 4.0, "Hz", "frames rendered per simulated second").range(0.1, 60)
        .add_double("led_intensity", 1.0, "-", "scale of the scenario's dock.led_power (guiding LEDs and marker backlight)").range(0, 5)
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
    if (if_nametoindex(ctx.params().get<std::string>("interface").c_str()) == 0)
      throw Error("interface '" + ctx.params().get<std::string>("interface") + "': no such network interface here");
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
    // A software trigger is served at the fake camera's next frame slot: 5 ms apart, or a
    // triggered frame waits up to a slot of Aravis's default rate. (Its thread polls
    // until the slot: at 1 kHz it spins a whole core.)
    arv_fake_camera_set_trigger_frequency(cam, 200.0);
    lockstep_ = lockstep::enabled();
    ctx.subscribe(topics::kGroundTruth, [this](const MsgPtr<m::GroundTruth>& g) {
      std::lock_guard lk(pose_m_);
      truth_ = g;
    });
    timer_ = ctx.timer(1.0 / ctx.params().get<double>("render_rate"), [this] { render(); });
    ctx.log().info("serving GigE Vision camera {} on {} ({}x{}; Mono8 until a client sets PixelFormat: Mono8, "
                   "Mono16, BayerRG8, BayerBG8, BayerGB8, BayerGR8)",
                   ctx.params().get<std::string>("serial"), ctx.params().get<std::string>("interface"), in_.width,
                   in_.height);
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
    // Colour only for a client that asked for a Bayer format (it costs more to render).
    guint32 pf = ARV_PIXEL_FORMAT_MONO_8;
    arv_fake_camera_read_register(arv_gv_fake_camera_get_fake_camera(gv_), ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT, &pf);
    const bool bayer = bayer_cell(pf).has_value();
    if (pf != logged_pf_) {
      if (served(pf))
        ctx_.log().info("serving {} ({})", format_name(pf), bayer ? "colour, as its Bayer mosaic" : "grey");
      else
        ctx_.log().error("PixelFormat {} is not served by sim::SimCamera (frames are black): set Mono8, Mono16, "
                         "BayerRG8, BayerBG8, BayerGB8 or BayerGR8",
                         format_name(pf));
      logged_pf_ = pf;
    }
    const sim::WorldPoses w = sim::poses_from_truth(*g);
    auto scene = sim::build_camera_scene(sc_, geom_, w, mount_);
    scene.env.led_intensity *= ctx_.params().get<double>("led_intensity");
    model_.render(scene, n_++, back_, bayer);
    {
      std::lock_guard lk(frame_m_);
      std::swap(frame_, back_);
      frame_bayer_ = bayer;
      frame_stamp_ns_ = ctx_.clock().now_ns();
      ++frame_seq_;
      converted_.release();  // of the previous frame
    }
    frame_cv_.notify_all();
  }

  // The newest frame as what a client's format needs (frame_m_ held): BGR for a Bayer
  // format that the rendered mosaic cannot give directly, grey for a mono format when
  // the frame is a mosaic (the client just switched). Converted once per frame.
  const cv::Mat& converted(bool want_bgr) {
    const int type = want_bgr ? CV_8UC3 : CV_8UC1;
    if (!converted_.empty() && converted_.type() == type) return converted_;
    if (want_bgr && frame_bayer_)
      cv::cvtColor(frame_, converted_, cv::COLOR_BayerBG2BGR);  // RGGB (OpenCV names it by its 2nd row)
    else if (want_bgr)
      cv::cvtColor(frame_, converted_, cv::COLOR_GRAY2BGR);  // a mono frame: grey in every channel
    else
      cv::cvtColor(frame_, converted_, cv::COLOR_BayerBG2GRAY);
    return converted_;
  }

  // Called by Aravis (its streaming thread) for every frame it sends: the newest rendering,
  // cut to the region and binned as the client configured, in the client's PixelFormat.
  // OffsetX/Y count output (binned) pixels, as GenICam's SFNC (and the camera driver) have it.
  // Bayer formats keep their phase: output pixel (x, y) carries the colour its format names
  // at (x & 1, y & 1), whatever the offsets. Where the rendered RGGB mosaic already has that
  // phase at the region's origin and there is no binning, it is copied; otherwise the mosaic
  // is debayered (bilinear, which keeps every rendered sample), area-averaged over the
  // binning and mosaicked again in the client's phase.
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
    cv::Mat out(h, w, CV_8UC1, data);
    out.setTo(0);
    if (!served(pixel_format)) return;  // refused (logged by render)
    const auto cell = bayer_cell(pixel_format);
    const int bpp = pixel_format == ARV_PIXEL_FORMAT_MONO_16 ? 2 : 1;
    bx = std::max<guint32>(1, bx), by = std::max<guint32>(1, by);
    std::unique_lock lk(me->frame_m_);
    if (me->lockstep_) {
      // Lockstep: each trigger gets a rendering newer than the last one served (this step's,
      // rendered by the timer in the same round), stamped with its simulated time; the
      // driver triggers again for one older than its trigger.
      me->frame_cv_.wait_for(lk, std::chrono::seconds(1), [me] { return me->frame_seq_ > me->served_seq_; });
      me->served_seq_ = me->frame_seq_;
      arv_buffer_set_timestamp(buffer, static_cast<guint64>(std::max<int64_t>(0, me->frame_stamp_ns_)));
    }
    const cv::Mat& f = me->frame_;
    if (f.empty()) return;
    // The region in sensor pixels; out's pixels beyond the sensor stay black.
    const int sx = static_cast<int>(ox * bx), sy = static_cast<int>(oy * by);
    cv::Rect roi(sx, sy, w * static_cast<int>(bx), h * static_cast<int>(by));
    roi &= cv::Rect(0, 0, f.cols, f.rows);
    if (roi.area() == 0) return;
    const cv::Size binned(std::max(1, roi.width / static_cast<int>(bx)), std::max(1, roi.height / static_cast<int>(by)));
    const cv::Rect dst(0, 0, std::min(w, binned.width), std::min(h, binned.height));
    const bool binning = bx > 1 || by > 1;
    if (cell) {
      const BayerCell here{{{kRggb[sy & 1][sx & 1], kRggb[sy & 1][(sx + 1) & 1]},
                            {kRggb[(sy + 1) & 1][sx & 1], kRggb[(sy + 1) & 1][(sx + 1) & 1]}}};
      if (me->frame_bayer_ && !binning && here == *cell) {
        f(roi).copyTo(out(dst));
        return;
      }
      cv::Mat bgr = me->converted(true)(roi);
      if (binning) cv::resize(bgr, bgr, binned, 0, 0, cv::INTER_AREA);
      for (int y = 0; y < dst.height; ++y) {
        const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(y);
        uint8_t* o = out.ptr<uint8_t>(y);
        const auto& row = (*cell)[y & 1];
        for (int x = 0; x < dst.width; ++x) o[x] = in[x][row[x & 1]];
      }
      return;
    }
    cv::Mat src = me->frame_bayer_ ? me->converted(false)(roi) : f(roi);
    if (binning) cv::resize(src, src, binned, 0, 0, cv::INTER_AREA);
    src(cv::Rect(0, 0, dst.width, dst.height)).copyTo(out(dst));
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
  bool frame_bayer_ = false;  // frame_ is an RGGB mosaic (else mono)
  cv::Mat converted_;         // frame_ as BGR or grey, when a client's format needed it
  guint32 logged_pf_ = 0;     // the PixelFormat last logged (render timer only)
  uint64_t n_ = 0;
  std::shared_ptr<Timer> timer_;
  bool lockstep_ = false;
  std::condition_variable frame_cv_;
  int64_t frame_stamp_ns_ = -1;          // simulated time of frame_ (frame_m_)
  uint64_t frame_seq_ = 0, served_seq_ = 0;  // renderings made, the last one served (frame_m_)
};

}  // namespace dockline::sim

DOCKLINE_REGISTER_COMPONENT(dockline::sim::SimCamera, "sim::SimCamera",
                            "simulated GigE Vision camera on loopback serving rendered frames of the SIL world")
