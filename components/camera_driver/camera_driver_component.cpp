// The camera driver: thin glue between AravisCamera (hardware) and DDS.
// Acquisition and reconnection run on one thread of their own (hardware I/O may block
// for seconds); it publishes directly (publishers are thread-safe). The executor only
// runs the summary timer and parameter requests.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "aravis_camera.hpp"
#include "camera_calibration.hpp"
#include "dockline/core/component.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/topics.hpp"
#include "frame_timing.hpp"

namespace dockline::camera_driver {

using Image = topics::m::Image;
using CameraInfo = topics::m::CameraInfo;

namespace {

constexpr double kTriggerTimeout = 1.0;  // [s] wall time for a triggered frame before triggering again
constexpr double kUnansweredLost = 3.5;  // [s] wall: triggering this long without any frame (3 tries take 3 s): camera lost
constexpr double kConnectHold = 30.0;    // [s] wall: lockstep waits this long for the camera at the start
constexpr double kPopTimeout = 0.1;      // [s] wait per buffer: bounds the reaction to stop and changes
constexpr double kProbeTimeout = 0.3;    // [s] GVCP answer expected within
constexpr double kLostAfter = 2.0;       // [s] without buffers (free-running) before the camera counts as lost
constexpr double kSummaryPeriod = 10.0;  // [s]

double steady_s() { return static_cast<double>(Clock::steady_ns()) * 1e-9; }

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace

class CameraDriver : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_string("camera", std::nullopt,
                    "GigE Vision address of the camera (IPv4, e.g. 127.0.0.1); a device id "
                    "only with allow_discovery")
        .read_only()
        .add_bool("allow_discovery", false,
                  "allow a camera id other than an address (Aravis then broadcasts a "
                  "discovery on every interface)")
        .read_only()
        .add_string("pixel_format", "Mono8", "GenICam PixelFormat")
        .choices({"Mono8", "Mono16", "BayerRG8", "BayerBG8", "BayerGB8", "BayerGR8", "RGB8", "BGR8"})
        .read_only()
        .add_int("binning", 1, "-", "horizontal and vertical binning")
        .range(1, 8)
        .read_only()
        .add_int("width", 0, "px", "image width in output (binned) pixels; 0 = as wide as the sensor allows")
        .range(0, 65535)
        .read_only()
        .add_int("height", 0, "px", "image height in output (binned) pixels; 0 = as high as the sensor allows")
        .range(0, 65535)
        .read_only()
        .add_int("offset_x", 0, "px", "left edge of the region in output (binned) pixels")
        .range(0, 65535)
        .read_only()
        .add_int("offset_y", 0, "px", "top edge of the region in output (binned) pixels")
        .range(0, 65535)
        .read_only()
        .add_double("exposure_us", 0.0, "us", "exposure time (ExposureAuto off); 0 = keep the camera's setting")
        .range(0, 1e8)
        .add_double("gain_db", 0.0, "dB", "analogue gain (GainAuto off); raw units on cameras with only GainRaw")
        .range(0, 48)
        .add_double("frame_rate", 4.0, "Hz", "AcquisitionFrameRate (free-running); 0 = keep the camera's setting")
        .range(0, 1000)
        .add_string("trigger_mode", "Off", "TriggerMode of the FrameStart trigger (On: frames only on a trigger)")
        .choices({"Off", "On"})
        .read_only()
        .add_string("trigger_source", "Software", "TriggerSource with trigger_mode On (Software: the driver triggers at trigger_rate)")
        .choices({"Software", "Line0", "Line1", "Line2"})
        .read_only()
        .add_double("trigger_rate", 0.0, "Hz", "software triggers per second of the component's clock (simulated time in SIL; in lockstep each step's frame is the rendering of that step); 0 = none")
        .range(0, 100)
        .read_only()
        .add_int("packet_size", 0, "B", "GVSP packet size (GevSCPSPacketSize); 0 = negotiate the largest that passes")
        .range(0, 65535)
        .read_only()
        .add_bool("packet_resend", true, "ask the camera to resend lost packets")
        .read_only()
        .add_string("socket_buffer", "auto", "stream socket receive buffer: auto (sized for a frame) or fixed")
        .choices({"auto", "fixed"})
        .read_only()
        .add_int("socket_buffer_size", 0, "B", "fixed: the buffer size (required); auto: upper limit (0 = none)")
        .range(0, 1 << 30)
        .read_only()
        .add_int("buffers", 4, "-", "stream buffers in the pool (allocated once, reused)")
        .range(2, 64)
        .read_only()
        .add_string("calibration_file", "",
                    "OpenCV YAML intrinsics of the full sensor; relative to the current "
                    "directory; empty = none (CameraInfo with zero intrinsics)")
        .read_only()
        .add_string("time_source", "receive",
                    "stamp: receive (component clock at arrival) or camera (camera "
                    "timestamp mapped to the component clock)")
        .choices({"receive", "camera"})
        .read_only()
        .add_double("reconnect_min_s", 0.5, "s", "first delay between reconnection attempts")
        .range(0.05, 60)
        .read_only()
        .add_double("reconnect_max_s", 5.0, "s",
                    "longest delay between reconnection attempts (doubling from the first)")
        .range(0.1, 600)
        .read_only()
        .add_string("frame_id", "camera_optical", "frame_id of images and camera info (x right, y down, z forward)")
        .read_only()
        .add_bool("hardware_roi", false,
                  "move the camera's own window (OffsetX/Y, Width, Height) to fusion/roi while it is fresh, "
                  "back to the configured region when it goes stale")
        .read_only()
        .add_double("hardware_roi_margin", 0.5, "-", "hardware_roi: the ROI grown by this fraction of its size on each side")
        .range(0, 10)
        .read_only()
        .add_int("hardware_roi_min", 512, "px", "hardware_roi: smallest window side (sensor pixels)")
        .range(16, 65535)
        .read_only()
        .add_double("hardware_roi_max_age", 1.0, "s", "hardware_roi: an older ROI (component clock) restores the configured region")
        .range(0.05, 60)
        .read_only()
        .add_double("hardware_roi_min_distance", 6.0, "m",
                    "hardware_roi: an ROI nearer than this (its z_c) restores the configured region, so the markers' "
                    "phase sees the whole frame")
        .range(0, 1000)
        .read_only();
  }

  explicit CameraDriver(Context& ctx)
      : ctx_(ctx), image_pub_(ctx.publisher(topics::kCameraImage)), info_pub_(ctx.publisher(topics::kCameraInfo)) {
    auto& p = ctx.params();
    s_.address = p.get<std::string>("camera");
    s_.allow_discovery = p.get<bool>("allow_discovery");
    s_.pixel_format = p.get<std::string>("pixel_format");
    s_.binning = p.get<int>("binning");
    s_.width = p.get<int>("width");
    s_.height = p.get<int>("height");
    s_.offset_x = p.get<int>("offset_x");
    s_.offset_y = p.get<int>("offset_y");
    s_.exposure_us = p.get<double>("exposure_us");
    s_.gain_db = p.get<double>("gain_db");
    s_.frame_rate = p.get<double>("frame_rate");
    s_.trigger_mode = p.get<std::string>("trigger_mode");
    s_.trigger_source = p.get<std::string>("trigger_source");
    const double trigger_rate = p.get<double>("trigger_rate");
    if (trigger_rate > 0 && (s_.trigger_mode != "On" || s_.trigger_source != "Software"))
      throw Error("trigger_rate: " + fixed(trigger_rate, 2) + " Hz needs trigger_mode: On and trigger_source: Software (they are " +
                  s_.trigger_mode + ", " + s_.trigger_source + ")");
    s_.packet_size = p.get<int>("packet_size");
    s_.packet_resend = p.get<bool>("packet_resend");
    s_.socket_buffer_auto = p.get<std::string>("socket_buffer") == "auto";
    s_.socket_buffer_size = p.get<int>("socket_buffer_size");
    s_.buffers = p.get<int>("buffers");
    camera_time_ = p.get<std::string>("time_source") == "camera";
    reconnect_min_ = p.get<double>("reconnect_min_s");
    reconnect_max_ = p.get<double>("reconnect_max_s");
    frame_id_ = p.get<std::string>("frame_id");

    if (s_.address.empty()) throw Error("camera: empty (give the camera's IPv4 address)");
    if (!AravisCamera::is_ipv4(s_.address) && !s_.allow_discovery)
      throw Error("camera: '" + s_.address + "' is not an IPv4 address; opening a camera by id runs a broadcast " +
                  "discovery on every interface (set allow_discovery: true to permit it)");
    if (!s_.socket_buffer_auto && s_.socket_buffer_size <= 0)
      throw Error("socket_buffer_size: must be > 0 with socket_buffer: fixed");
    if (reconnect_max_ < reconnect_min_)
      throw Error("reconnect_max_s (" + fixed(reconnect_max_, 2) + ") is below reconnect_min_s (" +
                  fixed(reconnect_min_, 2) + ")");
    if (auto f = p.get<std::string>("calibration_file"); !f.empty()) {
      try {
        calib_ = load_calibration(f);
      } catch (const std::exception& e) {
        throw Error(std::string("calibration_file: ") + e.what());
      }
      ctx.log().info("calibration {} ({}x{}, {})", calib_.file, calib_.width, calib_.height, calib_.distortion_model);
    }

    hw_roi_ = p.get<bool>("hardware_roi");
    hw_margin_ = p.get<double>("hardware_roi_margin");
    hw_min_ = p.get<int>("hardware_roi_min");
    hw_max_age_ns_ = static_cast<int64_t>(p.get<double>("hardware_roi_max_age") * 1e9);
    hw_min_distance_ = p.get<double>("hardware_roi_min_distance");
    if (hw_roi_)
      ctx.subscribe(topics::kCameraRoi, [this](const MsgPtr<topics::m::CameraRoi>& r) {
        std::lock_guard lk(cam_m_);
        roi_ = r;
      });
    if (hw_roi_)  // the markers the detector found: the window keeps them in view
      ctx.subscribe(topics::kMarkerDetections, [this](const MsgPtr<topics::m::MarkerDetections>& md) {
        if (md->markers._length == 0) return;
        double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
        for (uint32_t i = 0; i < md->markers._length; ++i)
          for (int k = 0; k < 4; ++k) {
            x0 = std::min(x0, md->markers._buffer[i].corners[2 * k]), x1 = std::max(x1, md->markers._buffer[i].corners[2 * k]);
            y0 = std::min(y0, md->markers._buffer[i].corners[2 * k + 1]), y1 = std::max(y1, md->markers._buffer[i].corners[2 * k + 1]);
          }
        std::lock_guard lk(cam_m_);
        markers_box_ = {x0, y0, x1, y1};
        markers_ns_ = md->header.stamp_ns;
      });

    // ACTIVE means frames flow: set by the acquisition thread.
    ctx.defer_activation();
    // A camera that is there but refuses the configuration stops the start here;
    // one that is not there yet is waited for.
    if (std::string why = connect_once(true); !why.empty()) report_waiting(why);

    ctx.on_param_change([this](const std::string& name, const ParamValue& v) { return check_change(name, v); });
    ctx.on_param_changed([this](const std::string& name) {
      if (name != "exposure_us" && name != "gain_db" && name != "frame_rate") return;
      std::lock_guard lk(m_);
      pending_[name] = ctx_.params().get<double>(name);
    });
    summary_ = ctx.executor().add_timer(
        kSummaryPeriod, [this] { log_summary(); }, true);
    if (trigger_rate > 0) trigger_timer_ = ctx.timer(1.0 / trigger_rate, [this] { trigger(); });
    summary_t_ = steady_s();
    thread_ = std::thread([this] { run(); });
  }

  ~CameraDriver() override {
    {
      std::lock_guard lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (summary_) summary_->cancel();
  }

 private:
  // ---- acquisition thread ------------------------------------------------------

  void run() {
    double backoff = reconnect_min_;
    while (!stopping()) {
      if (!cam_) {
        release_connect_hold();
        std::string why = connect_once(false);
        if (why.empty()) {
          backoff = reconnect_min_;
          continue;
        }
        report_waiting(why);
        wait(backoff);
        backoff = std::min(backoff * 2, reconnect_max_);
        continue;
      }
      apply_pending();
      if (!cam_) continue;
      if (hw_roi_ && !cam_->applied().triggered) {
        std::lock_guard lk(cam_m_);
        follow_roi_locked();
      }
      auto f = cam_->next(kPopTimeout);
      const double now = steady_s();
      if (f) {
        last_buffer_ = now;
        unanswered_since_ = NAN;
        if (accept_triggered(*f)) handle(*f);
        cam_->release();
      }
      check_trigger_timeout(now);
      const bool triggered = cam_->applied().triggered;
      if (cam_->control_lost()) {
        lose("its GVCP heartbeat failed (control lost)");
      } else if (!triggered && now - last_buffer_ > lost_after_) {
        lose("no frames for " + fixed(now - last_buffer_, 1) + " s");
      } else if (const double u = unanswered_since_; triggered && now - u > std::max(lost_after_, kUnansweredLost)) {
        // Triggered, no frame is due between triggers; but triggers that get no frame at
        // all (not even a late or stale one) mean a camera that no longer streams to us,
        // e.g. one still serving a client that died (a respawned driver): reconnect.
        lose("triggered for " + fixed(now - u, 1) + " s without a frame");
      } else {
        if (!triggered && !degraded_ && now - last_complete_ > lost_after_) {
          // Buffers come, but none complete: report it; reconnecting would not help.
          degraded_ = true;
          streaming_ = false;
          set_state(NodeState::Error, "camera " + s_.address + ": no complete frame for " +
                                          fixed(now - last_complete_, 1) + " s (" + last_status_ + ")");
        }
        if (now - stats_t_ >= 1.0) poll_stats(now);
      }
    }
    close_all();
  }

  // One attempt to open, configure and start the camera: "" when it streams, else why not.
  // At configure time (constructor) a camera that refuses the settings throws.
  std::string connect_once(bool configure_time) {
    if (AravisCamera::is_ipv4(s_.address)) {
      if (auto why = AravisCamera::probe(s_.address, kProbeTimeout)) return "camera " + s_.address + ": " + *why;
    }
    zombie_.reset();  // it answers again: releasing the lost camera's handles is quick now
    try {
      auto cam = std::make_unique<AravisCamera>(s_);
      check_calibration(cam->applied());
      cam->start();
      connected(std::move(cam));
      return "";
    } catch (const ConfigError& e) {
      if (configure_time) throw Error(e.what());
      config_error_ = true;
      return e.what();
    } catch (const ConnectError& e) {
      return e.what();
    }
  }

  void check_calibration(const AppliedSettings& a) const {
    if (calib_.empty()) return;
    if (static_cast<int>(calib_.width) != a.sensor_width || static_cast<int>(calib_.height) != a.sensor_height)
      throw ConfigError("calibration_file " + calib_.file + " is for " + std::to_string(calib_.width) + "x" +
                        std::to_string(calib_.height) + " px but the sensor of camera " + s_.address + " is " +
                        std::to_string(a.sensor_width) + "x" + std::to_string(a.sensor_height) +
                        " px (binning and ROI apply on top of a full-sensor calibration)");
  }

  void connected(std::unique_ptr<AravisCamera> cam) {
    {
      std::lock_guard lk(cam_m_);
      cam_ = std::move(cam);
      connected_once_ = true;
      if (trig_ && trig_->tries == 0) send_trigger_locked();  // the trigger that waited for us
    }
    const auto& a = cam_->applied();
    counter_.reconnected();
    offset_.reset();
    streaming_ = false;
    config_error_ = false;
    last_why_.clear();
    last_buffer_ = last_complete_ = stats_t_ = steady_s();
    degraded_ = false;
    const double rate = a.frame_rate > 0 ? a.frame_rate : s_.frame_rate;
    lost_after_ = rate > 0 ? std::max(kLostAfter, 3.0 / rate) : kLostAfter;
    {
      std::lock_guard lk(m_);
      bounds_ = cam_->bounds();
      have_bounds_ = true;
    }
    ctx_.log().info(
        "camera {} ({}): {} {}x{}+{}+{} binning {}x{}, exposure {} us, {} {}, {} Hz{}, packets {} B, "
        "{} buffers of {} B",
        s_.address, a.model, a.pixel_format, a.width, a.height, a.offset_x, a.offset_y, a.binning_x, a.binning_y,
        fixed(a.exposure_s * 1e6, 0), a.gain_feature.empty() ? "gain" : a.gain_feature, fixed(a.gain, 1),
        fixed(a.frame_rate, 2), a.triggered ? " (triggered)" : "", a.packet_size, s_.buffers, a.payload);
    if (a.triggered) set_active("waiting for triggers");
  }

  // The host sets FINISHED when it stops the component; the thread must not undo that.
  void set_state(NodeState st, const std::string& reason = "") {
    if (ctx_.state() != NodeState::Finished) ctx_.set_state(st, reason);
  }

  void set_active(const std::string& what) {
    streaming_ = true;
    degraded_ = false;
    set_state(NodeState::Active);
    ctx_.log().info("camera {}: {}", s_.address, what);
  }

  void report_waiting(const std::string& why) {
    if (config_error_)
      set_state(NodeState::Error, why);  // there, but refuses the settings
    else if (!ever_connected_ && !lost_)
      set_state(NodeState::Configuring, "waiting for " + why);
    // after a loss the state stays ERROR with the loss as reason
    if (why != last_why_) {
      ctx_.log().warn("{} (retrying every {}-{} s)", why, fixed(reconnect_min_, 1), fixed(reconnect_max_, 1));
      last_why_ = why;
    } else {
      ctx_.log().debug("{}", why);
    }
  }

  void lose(const std::string& why) {
    stats_base_ += cam_->stats();
    cam_->mark_lost();
    {
      std::lock_guard lk(cam_m_);
      zombie_ = std::move(cam_);  // released once the camera answers again (or abandoned at the end)
    }
    finish_trigger("the camera was lost");
    unanswered_since_ = NAN;
    lost_ = true;
    ++losses_;
    streaming_ = false;
    set_state(NodeState::Error, "camera " + s_.address + " lost: " + why);
  }

  void handle(const Frame& f) {
    if (!f.complete) {
      last_status_ = f.status;
      ++incomplete_;  // counted as dropped by the gap it leaves in frame_count
      ctx_.log().debug("camera {}: frame {} incomplete: {}", s_.address, f.frame_id, f.status);
      return;
    }
    const std::string enc = AravisCamera::encoding(f.pixel_format);
    if (enc.empty()) {
      ++incomplete_;
      ctx_.log().error("camera {}: frame {} has pixel format 0x{:08x}, which has no image encoding", s_.address,
                       f.frame_id, f.pixel_format);
      return;
    }
    AppliedSettings a;
    {
      std::lock_guard lk(cam_m_);  // the window may move on the executor (hardware_roi)
      a = cam_->applied();
    }
    if (static_cast<int>(f.width) != a.width || static_cast<int>(f.height) != a.height) {
      ++region_mismatch_;  // a frame of the window before the last move
      return;
    }
    const int64_t stamp = triggered_stamp().value_or(stamp_of(f));
    last_complete_ = last_buffer_;

    auto info = make_msg<CameraInfo>();
    info->header.stamp_ns = stamp;
    set_string(info->header.frame_id, frame_id_);
    fill_info(*info, a);
    info_pub_->publish(std::move(info));  // first: a consumer woken by the image finds its info

    auto img = make_msg<Image>();
    img->header.stamp_ns = stamp;
    set_string(img->header.frame_id, frame_id_);
    img->frame_count = counter_.next(f.frame_id);
    // Dropped frames: gaps in the camera's count (incomplete, no free buffer, lost on the wire).
    if (img->frame_count > last_count_ + 1 && last_count_ > 0) {
      ctx_.count_dropped(img->frame_count - last_count_ - 1);
      dropped_ += img->frame_count - last_count_ - 1;
    }
    last_count_ = img->frame_count;
    img->width = f.width;
    img->height = f.height;
    set_string(img->encoding, enc);
    img->is_bigendian = false;  // GigE Vision pixel data is little-endian
    img->step = f.step;
    std::memcpy(seq_resize(img->data, f.size), f.data, f.size);  // the buffer goes back to the pool
    img->exposure = a.exposure_s;
    img->gain = a.gain;
    img->roi_offset_x = static_cast<uint32_t>(a.offset_x * a.binning_x);
    img->roi_offset_y = static_cast<uint32_t>(a.offset_y * a.binning_y);
    img->roi_width = static_cast<uint32_t>(a.width * a.binning_x);
    img->roi_height = static_cast<uint32_t>(a.height * a.binning_y);
    img->binning_x = static_cast<uint32_t>(a.binning_x);
    img->binning_y = static_cast<uint32_t>(a.binning_y);
    image_pub_->publish(std::move(img));
    ++frames_;
    finish_trigger("");
    if (!streaming_ || degraded_)
      set_active("frames flowing (" + enc + " " + std::to_string(f.width) + "x" + std::to_string(f.height) + ")");
    ever_connected_ = true;
  }

  // As sensor_msgs/CameraInfo: intrinsics of the full sensor, binning and ROI (in
  // unbinned sensor pixels) beside them; consumers scale K and P themselves.
  void fill_info(CameraInfo& m, const AppliedSettings& a) const {
    m.width = calib_.empty() ? static_cast<uint32_t>(a.sensor_width) : calib_.width;
    m.height = calib_.empty() ? static_cast<uint32_t>(a.sensor_height) : calib_.height;
    set_string(m.distortion_model, calib_.distortion_model);
    seq_assign(m.d, std::span<const double>(calib_.d));
    std::copy(calib_.k.begin(), calib_.k.end(), m.k);
    std::copy(calib_.r.begin(), calib_.r.end(), m.r);
    std::copy(calib_.p.begin(), calib_.p.end(), m.p);
    m.binning_x = static_cast<uint32_t>(a.binning_x);
    m.binning_y = static_cast<uint32_t>(a.binning_y);
    m.roi_offset_x = static_cast<uint32_t>(a.offset_x * a.binning_x);
    m.roi_offset_y = static_cast<uint32_t>(a.offset_y * a.binning_y);
    m.roi_width = static_cast<uint32_t>(a.width * a.binning_x);
    m.roi_height = static_cast<uint32_t>(a.height * a.binning_y);
    m.exposure = a.exposure_s;
    m.gain = a.gain;
  }

  int64_t stamp_of(const Frame& f) {
    // Arrival: Aravis's completion time on the wall clock, the component clock in SIL.
    const bool wall = ctx_.clock().source() == ClockSource::Wall;
    const int64_t arrival = wall && f.system_ns > 0 ? f.system_ns : ctx_.clock().now_ns();
    if (!camera_time_) return arrival;
    if (f.camera_ns == 0) {
      if (!warned_no_camera_time_)
        ctx_.log().warn("camera {} gives no timestamps: stamping with the arrival time", s_.address);
      warned_no_camera_time_ = true;
      return arrival;
    }
    return offset_.map(f.camera_ns, arrival);
  }

  void poll_stats(double now) {
    const StreamStats s = cam_->stats();
    StreamStats total = stats_base_;
    total += s;
    underruns_ = total.underruns;
    resent_ = total.resent_packets;
    resend_requests_ = total.resend_requests;
    missing_ = total.missing_packets;
    stats_t_ = now;
  }

  void apply_pending() {
    std::map<std::string, double> todo;
    {
      std::lock_guard lk(m_);
      todo.swap(pending_);
    }
    for (auto& [name, v] : todo) {
      try {
        if (name == "exposure_us") {
          s_.exposure_us = v;
          if (v > 0) cam_->set_exposure_us(v);
        } else if (name == "gain_db") {
          s_.gain_db = v;
          cam_->set_gain(v);
        } else if (name == "frame_rate") {
          s_.frame_rate = v;
          if (v > 0) {
            cam_->set_frame_rate(v);
            lost_after_ = std::max(kLostAfter, 3.0 / v);
          }
        }
        ctx_.log().info("camera {}: {} = {} applied", s_.address, name, v);
      } catch (const ConfigError& e) {
        ctx_.log().error("{}", e.what());
      } catch (const ConnectError& e) {
        lose(e.what());
        return;
      }
    }
  }

  void close_all() {
    // A camera that does not answer would cost seconds of GVCP timeouts per request:
    // its handles are abandoned (the process is ending) instead of released.
    if (!cam_ && !zombie_) return;
    const bool answers = !AravisCamera::is_ipv4(s_.address) || !AravisCamera::probe(s_.address, kProbeTimeout);
    finish_trigger("the driver stops");
    std::lock_guard lk(cam_m_);
    for (auto* c : {&cam_, &zombie_}) {
      if (!*c) continue;
      if (!answers) (*c)->abandon();
      c->reset();
    }
    if (!answers) ctx_.log().info("camera {} does not answer: its handles were abandoned", s_.address);
  }

  bool stopping() {
    std::lock_guard lk(m_);
    return stop_;
  }
  void wait(double s) {
    std::unique_lock lk(m_);
    cv_.wait_for(lk, std::chrono::duration<double>(s), [this] { return stop_; });
  }

  // ---- software triggers (executor timer; frames on the acquisition thread) -------
  // In lockstep the trigger holds the round open until its frame is published, and the
  // frame must be the rendering of the trigger's time: a simulated camera stamps each
  // rendering with its simulated time, so an older one (rendered before this step's) is
  // superseded by triggering again.

  void trigger() {
    std::lock_guard lk(cam_m_);
    const int64_t now = ctx_.clock().now_ns();
    if (!cam_) {
      // Lockstep: the first frames must not depend on how long the camera takes to
      // connect, so simulated time waits for it (up to kConnectHold); after a loss it does not.
      if (lockstep::enabled() && !connected_once_ && !trig_) {
        trig_ = PendingTrigger{now, 0, steady_s(), lockstep::Hold("camera connection")};
      }
      return;
    }
    if (trig_) {
      ++trigger_misses_;
      ctx_.log().warn("camera {}: no frame for the trigger at {:.3f} s before the next one", s_.address,
                      static_cast<double>(trig_->t_ns) * 1e-9);
    }
    // The window for this frame is chosen here, on the executor, from the ROI this
    // executor has handled (in lockstep: the same every run), before the trigger.
    if (hw_roi_ && !trig_) follow_roi_locked();
    trig_ = PendingTrigger{now, 0, 0, lockstep::Hold("camera frame")};
    send_trigger_locked();
  }

  // ---- hardware ROI (cam_m_ held) ---------------------------------------------------
  // A fresh fusion/roi (full-sensor pixels) farther than hardware_roi_min_distance, and the
  // markers seen within the same age, together grown by hardware_roi_margin and at least
  // hardware_roi_min wide and high become the camera's window; with neither the
  // configured region comes back (so markers lost for longer are searched for whole). A window that still holds the ROI and is at most
  // four times the wanted area is kept (no reconfiguration for every small move).
  void follow_roi_locked() {
    if (!cam_) return;
    const auto& a = cam_->applied();
    const auto full = cam_->configured_region();
    const int64_t now = ctx_.clock().now_ns();
    AravisCamera::Region want = full;
    AravisCamera::Region need = full;  // what must be seen, in output pixels
    // What must be in view (full-sensor pixels): the ROI, and the markers seen lately.
    Box box;
    auto add = [&box](const Box& b) {
      box = box.x1 > box.x0 ? Box{std::min(box.x0, b.x0), std::min(box.y0, b.y0), std::max(box.x1, b.x1), std::max(box.y1, b.y1)}
                            : b;
    };
    if (roi_ && roi_->valid && roi_->width > 0 && roi_->height > 0 && now - roi_->header.stamp_ns <= hw_max_age_ns_ &&
        roi_->z_c >= hw_min_distance_)
      add({static_cast<double>(roi_->x), static_cast<double>(roi_->y), static_cast<double>(roi_->x + roi_->width),
           static_cast<double>(roi_->y + roi_->height)});
    if (markers_ns_ && now - *markers_ns_ <= hw_max_age_ns_) add(markers_box_);
    if (box.x1 > box.x0 && box.y1 > box.y0) {
      const double bx = std::max(1, a.binning_x), by = std::max(1, a.binning_y);
      const double w = box.x1 - box.x0, h = box.y1 - box.y0;
      const double gw = std::max<double>(hw_min_, w * (1 + 2 * hw_margin_)), gh = std::max<double>(hw_min_, h * (1 + 2 * hw_margin_));
      const double cx = box.x0 + w / 2, cy = box.y0 + h / 2;
      want = {static_cast<int>(std::floor((cx - gw / 2) / bx)), static_cast<int>(std::floor((cy - gh / 2) / by)),
              static_cast<int>(std::ceil(gw / bx)), static_cast<int>(std::ceil(gh / by))};
      need = {static_cast<int>(std::floor(box.x0 / bx)), static_cast<int>(std::floor(box.y0 / by)),
              static_cast<int>(std::ceil(w / bx)), static_cast<int>(std::ceil(h / by))};
    }
    want = cam_->snap(want);
    const auto cur = cam_->region();
    if (want == cur) return;
    if (!(want == full) && !(cur == full) && cur.contains(cam_->snap(need)) &&
        static_cast<double>(cur.width) * cur.height <= 4.0 * want.width * want.height)
      return;
    try {
      cam_->set_region(want);
      ++roi_changes_;
      ctx_.log().debug("camera {}: window {}x{}+{}+{}", s_.address, want.width, want.height, want.offset_x, want.offset_y);
    } catch (const std::exception& e) {
      // Refused or the link failed: the acquisition thread notices a lost camera by itself.
      if (roi_errors_++ < 5) ctx_.log().warn("camera {}: moving the window failed: {}", s_.address, e.what());
    }
  }

  // cam_m_ held.
  void send_trigger_locked() {
    if (!trig_ || !cam_) return;
    ++trig_->tries;
    trig_->sent_s = steady_s();
    if (std::isnan(unanswered_since_.load())) unanswered_since_ = trig_->sent_s;
    try {
      cam_->software_trigger();
    } catch (const ConnectError& e) {
      ctx_.log().warn("{}", e.what());
    }
  }

  // The acquisition thread: whether a frame answers the pending trigger (else it is stale
  // and the camera is triggered again, up to three times).
  bool accept_triggered(const Frame& f) {
    std::lock_guard lk(cam_m_);
    if (!trig_ || !lockstep::enabled() || f.camera_ns >= trig_->t_ns || trig_->tries >= 3) return true;
    if (superseded_++ < 5)
      ctx_.log().info("camera {}: frame {} rendered at {:.3f} s is older than the trigger at {:.3f} s: triggering again",
                      s_.address, f.frame_id, static_cast<double>(f.camera_ns) * 1e-9, static_cast<double>(trig_->t_ns) * 1e-9);
    send_trigger_locked();
    return false;
  }

  std::optional<int64_t> triggered_stamp() {
    std::lock_guard lk(cam_m_);
    if (trig_ && lockstep::enabled()) return trig_->t_ns;
    return std::nullopt;
  }

  void check_trigger_timeout(double now) {
    std::lock_guard lk(cam_m_);
    if (!trig_ || now - trig_->sent_s < kTriggerTimeout) return;
    if (trig_->tries < 3) {
      send_trigger_locked();
      return;
    }
    ++trigger_misses_;
    ctx_.log().warn("camera {}: no frame for the trigger at {:.3f} s after {} tries", s_.address,
                    static_cast<double>(trig_->t_ns) * 1e-9, trig_->tries);
    trig_.reset();
  }

  void release_connect_hold() {
    std::lock_guard lk(cam_m_);
    if (trig_ && trig_->tries == 0 && steady_s() - trig_->sent_s > kConnectHold) {
      ctx_.log().warn("camera {}: not connected after {:.0f} s; simulated time goes on without frames", s_.address,
                      kConnectHold);
      connected_once_ = true;  // do not hold again
      trig_.reset();
    }
  }

  void finish_trigger(const std::string& why) {
    std::lock_guard lk(cam_m_);
    if (!trig_) return;
    if (!why.empty()) ++trigger_misses_;
    trig_.reset();  // releases the lockstep hold
  }

  // ---- executor ----------------------------------------------------------------

  std::optional<std::string> check_change(const std::string& name, const ParamValue& v) {
    const double x = std::holds_alternative<double>(v) ? std::get<double>(v) : 0.0;
    std::lock_guard lk(m_);
    if (!have_bounds_) return std::nullopt;  // checked by the camera when it comes
    auto out = [&](double lo, double hi, const char* unit) -> std::optional<std::string> {
      if (x >= lo && x <= hi) return std::nullopt;
      return name + ": " + fixed(x, 3) + " " + unit + " is outside the bounds of camera " + s_.address + " [" +
             fixed(lo, 3) + ", " + fixed(hi, 3) + "] " + unit;
    };
    if (name == "exposure_us" && x > 0) return out(bounds_.exposure_us_min, bounds_.exposure_us_max, "us");
    if (name == "gain_db") return out(bounds_.gain_min, bounds_.gain_max, "dB");
    if (name == "frame_rate" && x > 0) return out(bounds_.frame_rate_min, bounds_.frame_rate_max, "Hz");
    return std::nullopt;
  }

  void log_summary() {
    const double now = steady_s();
    const uint64_t n = frames_;
    const double fps = static_cast<double>(n - summary_frames_) / std::max(now - summary_t_, 1e-3);
    summary_frames_ = n;
    summary_t_ = now;
    ctx_.log().info(
        "camera {}: {} frames ({} fps), {} dropped ({} incomplete); stream: {} underruns, packets {} "
        "missing, {} resend requests, {} resent; {} losses; {} window moves; state {}",
        s_.address, n, fixed(fps, 2), dropped_.load(), incomplete_.load(), underruns_.load(), missing_.load(),
        resend_requests_.load(), resent_.load(), losses_.load(), roi_changes_.load(), node_state_name(ctx_.state()));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<Image>> image_pub_;
  std::shared_ptr<Publisher<CameraInfo>> info_pub_;
  CameraSettings s_;  // the acquisition thread's (after construction)
  CameraCalibration calib_;
  bool camera_time_ = false;
  double reconnect_min_ = 0.5, reconnect_max_ = 5.0;
  std::string frame_id_;

  // Software triggers: cam_m_ guards cam_ against the timer (the thread alone changes it).
  struct PendingTrigger {
    int64_t t_ns = 0;  // component clock at the trigger
    int tries = 0;
    double sent_s = 0;  // steady clock of the last TriggerSoftware
    lockstep::Hold hold;
  };
  std::mutex cam_m_;
  std::optional<PendingTrigger> trig_;
  bool connected_once_ = false;  // (cam_m_)
  std::shared_ptr<Timer> trigger_timer_;
  std::atomic<uint64_t> trigger_misses_{0}, superseded_{0};
  std::atomic<double> unanswered_since_{NAN};  // [s] steady: the first trigger sent since the last frame of any kind
  // Hardware ROI (cam_m_).
  bool hw_roi_ = false;
  double hw_margin_ = 0.5;
  int hw_min_ = 512;
  int64_t hw_max_age_ns_ = 1000000000;
  double hw_min_distance_ = 6.0;
  std::shared_ptr<const topics::m::CameraRoi> roi_;
  struct Box {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // full-sensor pixels
  };
  Box markers_box_;                       // the last markers' box
  std::optional<int64_t> markers_ns_;     // its stamp
  std::atomic<uint64_t> roi_changes_{0}, roi_errors_{0}, region_mismatch_{0};

  // Acquisition thread only (and cam_m_ for the timer).
  std::unique_ptr<AravisCamera> cam_;
  std::unique_ptr<AravisCamera> zombie_;  // lost, not released yet (it would block on GVCP timeouts)
  FrameCounter counter_;
  ClockOffsetFilter offset_;
  bool streaming_ = false, ever_connected_ = false, lost_ = false, config_error_ = false;
  bool warned_no_camera_time_ = false;
  bool degraded_ = false;  // buffers arrive, but only incomplete ones
  std::string last_why_, last_status_;
  double last_buffer_ = 0, last_complete_ = 0, stats_t_ = 0, lost_after_ = kLostAfter;
  StreamStats stats_base_;  // of the connections before this one
  uint64_t last_count_ = 0;

  // Shared with the executor.
  std::atomic<uint64_t> frames_{0}, dropped_{0}, incomplete_{0}, underruns_{0}, resent_{0}, resend_requests_{0},
      missing_{0}, losses_{0};
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::map<std::string, double> pending_;
  AravisCamera::Bounds bounds_;
  bool have_bounds_ = false;

  // Executor only.
  std::shared_ptr<Timer> summary_;
  uint64_t summary_frames_ = 0;
  double summary_t_ = 0;

  std::thread thread_;
};

}  // namespace dockline::camera_driver

DOCKLINE_REGISTER_COMPONENT(dockline::camera_driver::CameraDriver, "camera_driver::CameraDriver",
                            "GigE Vision camera (Aravis): camera/image and camera/info")
