// camera_detector::CameraDetector: LEDs (inside the FLS-derived ROI) and ArUco
// markers with the dock's pose, on every camera frame.
#include <mutex>
#include <string>

#include <opencv2/imgproc.hpp>

#include "dockline/camera_detector/camera_detector.hpp"
#include "dockline/core/component.hpp"
#include "dockline/topics.hpp"

namespace dockline::camera_detector {

namespace m = topics::m;

class CameraDetector : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_bool("use_roi", true, "search the LEDs only inside fusion/roi (false: the whole frame, for comparison)")
        .add_double("roi_max_age", 1.0, "s", "an older ROI is not used (the frame is searched whole, or not at all)")
        .range(0, 60)
        .add_bool("require_roi", false, "with use_roi: no ROI (or a stale one) means no LED search")
        .add_int("h_min", 70, "", "LED hue lower bound (OpenCV 0..180)").range(0, 180)
        .add_int("h_max", 100, "", "LED hue upper bound").range(0, 180)
        .add_int("s_min", 50, "", "LED saturation lower bound").range(0, 255)
        .add_int("v_min", 240, "", "LED brightness lower bound").range(0, 255)
        .add_int("v_saturated", 250, "", "brightness accepted at any hue (saturated centres)").range(0, 255)
        .add_double("led_min_area", 20.0, "px^2", "smallest LED blob").range(1, 1e7)
        .add_bool("aruco", true, "detect ArUco markers and the dock's pose")
        .add_bool("aruco3", true, "OpenCV's faster ArUco3 detection mode")
        .add_bool("aruco_windowed", true, "look for markers where they were in the last frame (their box grown by aruco_margin), else in the fresh fusion/roi grown by aruco_margin; the whole frame without either, and every aruco_full_every-th frame")
        .add_double("aruco_margin", 1.0, "-", "aruco_windowed: growth of a window on each side, as a fraction of its size").range(0, 5)
        .add_int("aruco_full_every", 8, "-", "aruco_windowed: every n-th frame is searched whole all the same (0: never)").range(0, 1000)
        .add_int("dictionary", 0, "", "cv::aruco predefined dictionary (0 = DICT_4X4_50)").range(0, 20).read_only()
        .add_doubles("marker_ids", std::vector<double>{0, 1, 2, 3}, "", "ids of the four markers (yaw 0, 90, 180, 270 deg)")
        .read_only()
        .add_double("marker_size", 0.12, "m", "side of each marker's black pattern").range(0.01, 2).read_only();
  }

  explicit CameraDetector(Context& ctx)
      : ctx_(ctx),
        leds_pub_(ctx.publisher(topics::kLedDetections)),
        markers_pub_(ctx.publisher(topics::kMarkerDetections)) {
    auto& p = ctx.params();
    auto ids = p.get<std::vector<double>>("marker_ids");
    if (ids.size() != 4) throw Error("marker_ids needs the 4 ids of the dock's markers");
    for (int i = 0; i < 4; ++i) geom_.marker_ids[i] = static_cast<int>(ids[i]);
    geom_.marker_size = p.get<double>("marker_size");
    geom_.aruco_dictionary = p.get<int>("dictionary");
    MarkerParams mp;
    mp.dictionary = geom_.aruco_dictionary;
    mp.aruco3 = p.get<bool>("aruco3");
    markers_ = std::make_unique<MarkerDetector>(mp);
    ctx.subscribe(topics::kCameraInfo, [this](const MsgPtr<m::CameraInfo>& ci) {
      const auto in = PinholeCamera::from_k(ci->k, ci->d._buffer, static_cast<int>(ci->d._length),
                                            static_cast<int>(ci->width), static_cast<int>(ci->height));
      std::lock_guard lk(m_);
      intr_ = in;
    });
    ctx.subscribe(topics::kCameraRoi, [this](const MsgPtr<m::CameraRoi>& r) {
      std::lock_guard lk(m_);
      roi_ = r;
    });
    ctx.subscribe(topics::kCameraImage, [this](const MsgPtr<m::Image>& im) { on_frame(*im); });
  }

 private:
  void on_frame(const m::Image& im) {
    std::optional<Intrinsics> in;
    std::shared_ptr<const m::CameraRoi> roi;
    {
      std::lock_guard lk(m_);
      in = intr_;
      roi = roi_;
    }
    if (!in) return;  // intrinsics come with camera/info
    // The calibration is the full sensor's; this image may be a hardware ROI, binned.
    const ImageWindow win{static_cast<int>(im.roi_offset_x), static_cast<int>(im.roi_offset_y),
                          std::max<int>(1, static_cast<int>(im.binning_x)), std::max<int>(1, static_cast<int>(im.binning_y))};
    const PinholeCamera cam = in->for_image(win.x0, win.y0, static_cast<int>(im.roi_width),
                                            static_cast<int>(im.roi_height), win.bx, win.by);
    const std::string enc = im.encoding ? im.encoding : "";
    auto& p = ctx_.params();
    // ROI: the FLS-derived window, if fresh (in image pixels).
    std::optional<cv::Rect> window;
    bool search = true;
    if (p.get<bool>("use_roi")) {
      const double age = roi ? static_cast<double>(im.header.stamp_ns - roi->header.stamp_ns) * 1e-9 : 1e9;
      if (roi && roi->valid && std::abs(age) <= p.get<double>("roi_max_age")) {
        // fusion's window is in full-sensor pixels
        const Eigen::Vector2d a = win.to_image(roi->x, roi->y);
        const Eigen::Vector2d b = win.to_image(roi->x + roi->width, roi->y + roi->height);
        window = cv::Rect(cv::Point(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y()))),
                          cv::Point(static_cast<int>(std::ceil(b.x())), static_cast<int>(std::ceil(b.y()))));
      }
      else if (p.get<bool>("require_roi"))
        search = false;
    }
    std::optional<FrameViews> views;
    std::string why;
    if (im.data._length < static_cast<uint64_t>(im.step) * im.height || im.step < im.width) {
      why = "size " + std::to_string(im.data._length) + " bytes is short of step x height";
    } else {
      const cv::Mat raw(static_cast<int>(im.height), static_cast<int>(im.width), CV_8UC1, im.data._buffer, im.step);
      // Colour only where the LEDs are searched (the whole frame without a window).
      views = window ? frame_views(raw, enc, *window) : search ? frame_views(raw, enc) : frame_views(raw, enc, cv::Rect());
      if (!views) why = "encoding '" + enc + "' is not handled (mono8, bayer_rggb8, bayer_bggr8, bayer_gbrg8, bayer_grbg8)";
    }
    if (!why.empty()) {
      ctx_.count_dropped();
      ++dropped_;
      // Every frame would say the same: the first of each reason at warn, the rest at debug.
      if (why != last_drop_)
        ctx_.log().warn("frame {} dropped: {} ({} dropped so far)", im.frame_count, why, dropped_);
      else
        ctx_.log().debug("frame {} dropped: {} ({} dropped so far)", im.frame_count, why, dropped_);
      last_drop_ = why;
      return;
    }
    const cv::Mat& colour = views->bgr;
    const cv::Mat& grey = views->grey;
    LedParams lp;
    lp.h_min = p.get<int>("h_min"), lp.h_max = p.get<int>("h_max"), lp.s_min = p.get<int>("s_min");
    lp.v_min = p.get<int>("v_min"), lp.v_saturated = p.get<int>("v_saturated");
    lp.min_area_px = p.get<double>("led_min_area");
    auto leds = search ? detect_leds(colour.empty() ? grey : colour, window, lp, cam) : std::vector<LedBlob>{};
    auto out = make_msg<m::LedDetections>();
    out->header.stamp_ns = im.header.stamp_ns;
    set_string(out->header.frame_id, get_string(im.header.frame_id));
    out->frame_count = im.frame_count;
    out->roi_used = window.has_value();
    if (window) {  // in full-sensor pixels, as fusion sent it
      const Eigen::Vector2d a = win.to_sensor(window->x, window->y);
      out->roi_x = static_cast<uint32_t>(std::max(0.0, std::round(a.x()))), out->roi_y = static_cast<uint32_t>(std::max(0.0, std::round(a.y())));
      out->roi_width = static_cast<uint32_t>(window->width * win.bx), out->roi_height = static_cast<uint32_t>(window->height * win.by);
    }
    auto* d = seq_resize(out->detections, leds.size());
    for (std::size_t i = 0; i < leds.size(); ++i) {
      const Eigen::Vector2d px = win.to_sensor(leds[i].px.x, leds[i].px.y);  // published in full-sensor pixels
      d[i] = {px.x(), px.y(), leds[i].area, leds[i].dir.azimuth, leds[i].dir.elevation, leds[i].score};
    }
    leds_pub_->publish(std::move(out));
    if (!p.get<bool>("aruco")) return;
    // Markers where they were a frame ago, else where the sonar and fusion put the dock;
    // a whole 9 MP frame costs ~100 ms of ArUco here (`dockline bench perception`).
    std::optional<cv::Rect> marker_window;
    const cv::Rect frame_rect(0, 0, grey.cols, grey.rows);
    const int every = p.get<int>("aruco_full_every");
    const bool full_turn = every > 0 && frames_++ % every == 0;
    if (p.get<bool>("aruco_windowed") && !full_turn) {
      const double g = p.get<double>("aruco_margin");
      auto grow = [&](const cv::Rect& r) {
        const int mx = std::max(200, static_cast<int>(r.width * g)), my = std::max(200, static_cast<int>(r.height * g));
        return cv::Rect(r.x - mx, r.y - my, r.width + 2 * mx, r.height + 2 * my) & frame_rect;
      };
      const double since = static_cast<double>(im.header.stamp_ns - last_markers_ns_) * 1e-9;
      if (last_markers_ && since >= 0 && since <= 0.6) {
        // The box is kept in full-sensor pixels: the camera's window may have moved since.
        const Eigen::Vector2d a = win.to_image(last_markers_->x, last_markers_->y);
        const Eigen::Vector2d b = win.to_image(last_markers_->x + last_markers_->width, last_markers_->y + last_markers_->height);
        const cv::Rect here(cv::Point(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y()))),
                            cv::Point(static_cast<int>(std::ceil(b.x())), static_cast<int>(std::ceil(b.y()))));
        marker_window = grow(here);
        if (marker_window->area() == 0) marker_window.reset();  // outside this frame's window: search it whole
      } else if (window) {
        marker_window = grow(*window);
      }
    }
    auto found = markers_->detect(grey, marker_window);
    if (!found.empty()) {
      cv::Rect box;  // in full-sensor pixels
      for (auto& f : found)
        for (auto& c : f.corners) {
          const Eigen::Vector2d q = win.to_sensor(c.x, c.y);
          box |= cv::Rect(static_cast<int>(q.x()), static_cast<int>(q.y()), 1, 1);
        }
      last_markers_ = box;
      last_markers_ns_ = im.header.stamp_ns;
    }
    auto pose = estimate_dock_pose(found, geom_, cam);
    auto mk = make_msg<m::MarkerDetections>();
    mk->header.stamp_ns = im.header.stamp_ns;
    set_string(mk->header.frame_id, get_string(im.header.frame_id));
    mk->frame_count = im.frame_count;
    auto* md = seq_resize(mk->markers, found.size());
    for (std::size_t i = 0; i < found.size(); ++i) {
      md[i].id = found[i].id;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d c = win.to_sensor(found[i].corners[k].x, found[i].corners[k].y);
        md[i].corners[2 * k] = c.x(), md[i].corners[2 * k + 1] = c.y();
      }
      md[i].reprojection_error = pose.reprojection_error;
    }
    mk->pose_valid = pose.valid;
    if (pose.valid) {
      Eigen::Quaterniond q(pose.T_cam_comp.linear());
      for (int k = 0; k < 3; ++k) mk->position[k] = pose.T_cam_comp.translation()[k];
      mk->orientation[0] = q.x(), mk->orientation[1] = q.y(), mk->orientation[2] = q.z(), mk->orientation[3] = q.w();
      for (int a = 0; a < 36; ++a) mk->covariance[a] = pose.covariance(a / 6, a % 6);
      mk->markers_used = static_cast<uint32_t>(pose.markers_used);
      mk->reprojection_error = pose.reprojection_error;
    }
    markers_pub_->publish(std::move(mk));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::LedDetections>> leds_pub_;
  std::shared_ptr<Publisher<m::MarkerDetections>> markers_pub_;
  DockGeometry geom_;
  std::unique_ptr<MarkerDetector> markers_;
  std::mutex m_;
  std::optional<Intrinsics> intr_;
  std::shared_ptr<const m::CameraRoi> roi_;
  // aruco_windowed: where markers were last seen (image pixels), and when.
  std::optional<cv::Rect> last_markers_;  // the markers' box in the last frame that had them, full-sensor pixels
  int64_t last_markers_ns_ = 0;
  uint64_t frames_ = 0;
  uint64_t dropped_ = 0;   // frames (on_frame runs on one executor thread)
  std::string last_drop_;  // the last reason logged at warn
};

}  // namespace dockline::camera_detector

DOCKLINE_REGISTER_COMPONENT(dockline::camera_detector::CameraDetector, "camera_detector::CameraDetector",
                            "LED blobs (in the FLS ROI) and ArUco dock pose from camera frames")
