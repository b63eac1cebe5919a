// sonar_detector::SonarDetector: the FLS pipeline of paper §3.1 on every ping;
// publishes every candidate with the tracked dock marked.
#include <mutex>

#include "dockline/base/frames.hpp"
#include "dockline/core/component.hpp"
#include "dockline/sonar_detector/fls_detector.hpp"
#include "dockline/topics.hpp"

namespace dockline::sonar_detector {

namespace m = topics::m;

class SonarDetector : public dockline::Component {
 public:
  static ParamSchema schema() {
    ParamSchema s;
    declare_vehicle_mounts(s);  // config/vehicle.yaml; motion compensation needs the sonar's place
    return s.add_bool("mask", true, "mask constant-azimuth artifacts (Hough)")
        .add_bool("averaging", true, "two-frame motion-compensated averaging (eq. 3-4)")
        .add_int("median_kernel", 5, "px", "median blur kernel (odd; 1 = off)").range(1, 15)
        .add_double("max_range", 50.0, "m", "detection only up to this range").range(1, 200)
        .add_double("cluster_distance", 3.0, "m", "fragments closer than this are one object (platform diagonal)").range(0.1, 50)
        .add_double("dock_extent_min", 0.1, "m", "smallest extent of the dock seen by the sonar").range(0.01, 50)
        .add_double("dock_extent_max", 3.0, "m", "largest extent of the dock (platform 1.4 x 2.6 m)").range(0.1, 50);
  }

  explicit SonarDetector(Context& ctx) : ctx_(ctx), pub_(ctx.publisher(topics::kSonarDetections)) {
    rebuild();
    ctx.on_param_changed([this](const std::string&) {
      std::lock_guard lk(m_);
      rebuild();
    });
    ctx.subscribe(topics::kNavState, [this](const MsgPtr<m::NavState>& n) {
      std::lock_guard lk(m_);
      nav_ = n;
    });
    ctx.subscribe(topics::kSonarImage, [this](const MsgPtr<m::SonarImage>& s) { on_ping(*s); });
  }

 private:
  void rebuild() {
    auto& p = ctx_.params();
    FlsDetectorParams fp;
    fp.mask_enabled = p.get<bool>("mask");
    fp.averaging_enabled = p.get<bool>("averaging");
    fp.median_kernel = p.get<int>("median_kernel");
    fp.max_range = p.get<double>("max_range");
    fp.cluster_distance = p.get<double>("cluster_distance");
    fp.dock.min_extent = p.get<double>("dock_extent_min");
    fp.dock.max_extent = p.get<double>("dock_extent_max");
    const SensorMount sonar = vehicle_mounts(p).sonar;
    fp.mount = {sonar.t_body.x(), sonar.t_body.y(), 0.0};  // the plane of the fan (eq. 4)
    det_ = std::make_unique<FlsDetector>(fp);  // throws naming a bad parameter
  }

  void on_ping(const m::SonarImage& s) {
    // 8-bit samples are used as they are; 16 and 32-bit ones (a real sonar's wider data)
    // keep their top 8 bits.
    const uint32_t bytes = s.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8    ? 1
                           : s.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT16 ? 2
                           : s.dtype == dockline_msgs_msg_dds__SonarImage__DTYPE_UINT32 ? 4
                                                                                        : 0;
    if (bytes == 0 || s.data._length != s.n_beams * s.n_bins * bytes || s.beam_azimuths._length != s.n_beams ||
        s.ranges._length != s.n_bins || s.n_beams < 2 || s.n_bins < 2) {
      ctx_.count_dropped();
      ctx_.log().warn("ping {} dropped: malformed (beams {}, bins {}, {} bytes, dtype {})", s.ping_number, s.n_beams,
                      s.n_bins, s.data._length, s.dtype);
      return;
    }
    std::lock_guard lk(m_);
    Pose pose;
    if (nav_) pose = {nav_->north, nav_->east, nav_->yaw};
    cv::Mat img;
    const int rows = static_cast<int>(s.n_bins), cols = static_cast<int>(s.n_beams);
    if (bytes == 1) img = cv::Mat(rows, cols, CV_8UC1, s.data._buffer);
    else if (bytes == 2) cv::Mat(rows, cols, CV_16UC1, s.data._buffer).convertTo(img, CV_8U, 1.0 / 256);
    else cv::Mat(rows, cols, CV_32SC1, s.data._buffer).convertTo(img, CV_8U, 1.0 / (1 << 24));
    az_.assign(s.beam_azimuths._buffer, s.beam_azimuths._buffer + s.n_beams);
    rg_.assign(s.ranges._buffer, s.ranges._buffer + s.n_bins);
    det_->process(img, az_, rg_, pose, result_);
    auto out = make_msg<m::SonarDetections>();
    out->header.stamp_ns = s.header.stamp_ns;
    set_string(out->header.frame_id, get_string(s.header.frame_id));
    out->ping_number = s.ping_number;
    out->threshold = result_.threshold;
    auto* d = seq_resize(out->detections, result_.candidates.size());
    for (std::size_t i = 0; i < result_.candidates.size(); ++i) {
      const auto& c = result_.candidates[i];
      d[i].range = c.range, d[i].azimuth = c.azimuth, d[i].range_extent = c.range_extent;
      d[i].azimuth_extent = c.azimuth_extent, d[i].area = c.area, d[i].mean_intensity = c.mean_intensity;
      d[i].score = c.score, d[i].track_id = c.track_id < 0 ? 0 : static_cast<uint32_t>(c.track_id);
      d[i].is_tracked = c.is_tracked;
    }
    pub_->publish(std::move(out));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::SonarDetections>> pub_;
  std::mutex m_;
  std::unique_ptr<FlsDetector> det_;
  std::shared_ptr<const m::NavState> nav_;
  std::vector<float> az_, rg_;
  Result result_;
};

}  // namespace dockline::sonar_detector

DOCKLINE_REGISTER_COMPONENT(dockline::sonar_detector::SonarDetector, "sonar_detector::SonarDetector",
                            "FLS dock detection (Hough masking, averaging, threshold, clustering, tracking)")
