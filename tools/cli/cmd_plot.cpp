// plot: figures from MCAP recordings (paper Fig. 16b, 17, 19b, 22, 24, 25), as PNG.
// The recording holds the CDR bytes as DDS delivered them; they are turned back into
// dockline's C structs with Cyclone's own stream reader on the type's ops, after the
// same validation Cyclone applies to received samples (reflect::deserialize), so a corrupt
// message is an error, never a crash.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/msg.hpp"
#include "dockline/recorder/mcap.hpp"
#include "dockline/reflect.hpp"
#include "dockline/topics.hpp"
#include "plot_trajectory.hpp"
#include "snapshot.hpp"

namespace dockline::cli {

namespace {

namespace mcap = recorder::mcap;
using namespace topics::m;
using SonarDetection = dockline_msgs_msg_dds__SonarDetection_;

// An opened recording and the names of what it holds, for error messages.
struct Recording {
  std::string file;
  std::unique_ptr<mcap::Bag> r;  // a file, or a bag of several
  uint64_t t0 = 0, t1 = 0;  // log time span [ns]

  explicit Recording(const std::string& path) : file(path) {
    if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
    try {
      r = std::make_unique<mcap::Bag>(path);
    } catch (const mcap::FormatError& e) {
      throw Error(path + " is not a readable MCAP recording: " + e.what());
    }
    const auto& st = r->statistics();
    t0 = st.message_start_time, t1 = st.message_end_time;
    if (st.message_count == 0 || t1 < t0) throw Error(path + " holds no messages");
  }
  double span_s() const { return static_cast<double>(t1 - t0) * 1e-9; }
  double rel_s(uint64_t log_time) const { return (static_cast<double>(log_time) - static_cast<double>(t0)) * 1e-9; }
  std::string topic_list() const {
    std::string s;
    for (auto& [id, c] : r->channels()) s += (s.empty() ? "" : ", ") + c.topic;
    return s.empty() ? "(none)" : s;
  }
  // The channel of `topic` when present; throws when it carries another type than T.
  template <Message T>
  const mcap::Channel* find(const std::string& topic) const {
    const mcap::Channel* c = r->channel(topic);
    if (!c) return nullptr;
    const mcap::Schema* s = r->schema_of(*c);
    const std::string want = MsgTraits<T>::descriptor()->m_typename;
    if (!s || s->name != want)
      throw Error(topic + " in " + file + " has type " + (s ? s->name : std::string("(no schema)")) + "; expected " + want);
    if (c->message_encoding != "cdr")
      throw Error(topic + " in " + file + " is encoded as '" + c->message_encoding + "', not cdr");
    return c;
  }
  template <Message T>
  const mcap::Channel& need(const std::string& topic) const {
    if (auto* c = find<T>(topic)) return *c;
    throw Error("no " + topic + " in " + file + "; topics are: " + topic_list());
  }
  // --at SECONDS (from the recording's start) as a log time; outside the span is an error.
  uint64_t at(double s) const {
    if (!(s >= 0 && s <= span_s() + 1e-9))
      throw Error("--at " + fmt("%.3f", s) + " s is outside " + file + ", which spans 0 .. " + fmt("%.3f", span_s()) + " s");
    return t0 + static_cast<uint64_t>(std::llround(s * 1e9));
  }
};

// One recorded message turned back into its C struct (freed with the shared_ptr), through
// reflect::deserialize: the validation Cyclone applies to received samples, and its guard.
template <Message T>
std::shared_ptr<T> decode(const mcap::MessageView& m, const std::string& file) {
  auto bad = [&](const std::string& why) {
    return Error(m.channel->topic + " message " + std::to_string(m.sequence) + " in " + file + ": " + why);
  };
  // Encapsulation 00 00 / 00 01: plain CDR, as Cyclone writes dockline's @final types.
  if (m.data.size() >= 2 && (m.data[0] != 0 || m.data[1] > 1)) throw bad("not plain (XCDR1) CDR");
  static const reflect::TypeInfo* const type = reflect::find_type(MsgTraits<T>::descriptor()->m_typename);
  if (!type) throw bad(std::string(MsgTraits<T>::descriptor()->m_typename) + " has no reflection table");
  try {
    return std::static_pointer_cast<T>(reflect::deserialize(*type, m.data));
  } catch (const std::runtime_error& e) {
    throw bad(e.what());
  }
}

// All messages of a topic, decoded, with their log times; optionally in a window.
template <Message T>
std::vector<std::pair<uint64_t, std::shared_ptr<T>>> read_all(const Recording& rec, const std::string& topic,
                                                              std::optional<uint64_t> from = {},
                                                              std::optional<uint64_t> to = {}) {
  std::vector<std::pair<uint64_t, std::shared_ptr<T>>> out;
  rec.r->for_each({{topic}, from, to}, [&](const mcap::MessageView& m) {
    out.emplace_back(m.log_time, decode<T>(m, rec.file));
    return true;
  });
  return out;
}

// The message of `topic` whose log time is nearest to `t` (a first pass reads only the
// index times, so big frames are decoded once).
template <Message T>
std::pair<uint64_t, std::shared_ptr<T>> nearest(const Recording& rec, const std::string& topic, uint64_t t) {
  std::optional<uint64_t> best;
  auto dist = [&](uint64_t x) { return x > t ? x - t : t - x; };
  rec.r->for_each({{topic}, {}, {}}, [&](const mcap::MessageView& m) {
    if (!best || dist(m.log_time) < dist(*best)) best = m.log_time;
    return m.log_time <= t;  // log-time order: past `t`, later messages only get farther
  });
  if (!best) throw Error("no messages on " + topic + " in " + rec.file);
  std::shared_ptr<T> msg;
  rec.r->for_each({{topic}, *best, *best + 1}, [&](const mcap::MessageView& m) {
    msg = decode<T>(m, rec.file);
    return false;
  });
  return {*best, msg};
}

// Of `items` (header-stamped), the one with the same counter, else the nearest stamp.
template <class T, class Key>
std::shared_ptr<T> match(const std::vector<std::pair<uint64_t, std::shared_ptr<T>>>& items, Key key, int64_t stamp,
                         uint64_t T::*counter) {
  std::shared_ptr<T> best;
  int64_t bd = std::numeric_limits<int64_t>::max();
  for (auto& [lt, m] : items) {
    if (m.get()->*counter == key) return m;
    int64_t d = std::llabs(m->header.stamp_ns - stamp);
    if (d < bd) bd = d, best = m;
  }
  return best;
}

void write_png(const cv::Mat& img, const std::string& path) {
  if (!cv::imwrite(path, img)) throw Error("cannot write " + path);
  std::printf("%s: %dx%d\n", path.c_str(), img.cols, img.rows);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, const cv::Scalar& c, double scale = 0.5) {
  // Dark outline first: readable on any background (sonar fans and camera frames alike).
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

// ---- trajectory ------------------------------------------------------------------

int plot_trajectory_cmd(const Recording& rec, const std::string& vns, const std::string& out) {
  const std::string t_nav = topic_in(vns, topics::kNavState), t_fix = topic_in(vns, topics::kDockFix),
                    t_est = topic_in(vns, topics::kDockEstimate), t_gs = topic_in(vns, topics::kGuidanceState),
                    t_truth = topic_in(vns, topics::kGroundTruth);
  const bool has_nav = rec.find<NavState>(t_nav), has_truth = rec.find<GroundTruth>(t_truth);
  if (!has_nav && !has_truth)
    throw Error("no " + t_nav + " or " + t_truth + " in " + rec.file + "; topics are: " + rec.topic_list());
  // Optional topics, but when present they must carry the expected types.
  rec.find<DockFix>(t_fix);
  rec.find<DockEstimate>(t_est);
  rec.find<GuidanceState>(t_gs);

  TrajectoryData d;
  d.title = "dockline recording: " + std::filesystem::path(rec.file).filename().string() + " (" +
            fmt("%.1f", rec.span_s()) + " s)";
  std::string state_name;
  auto thin = [](std::vector<Eigen::Vector3d>& v, const Eigen::Vector3d& p) {
    // 5 cm steps, as `mission run` keeps them: a long recording stays a light polyline.
    if (v.empty() || (v.back() - p).norm() > 0.05) v.push_back(p);
  };
  rec.r->for_each({{t_nav, t_fix, t_est, t_gs, t_truth}, {}, {}}, [&](const mcap::MessageView& m) {
    const std::string& t = m.channel->topic;
    if (t == t_nav) {
      auto n = decode<NavState>(m, rec.file);
      thin(d.vehicle_nav, {n->north, n->east, n->depth});
    } else if (t == t_truth) {
      auto g = decode<GroundTruth>(m, rec.file);
      Eigen::Vector3d v(g->vehicle_position[0], g->vehicle_position[1], g->vehicle_position[2]);
      if (d.vehicle_truth.empty() || (d.vehicle_truth.back() - v).norm() > 0.05) {
        d.vehicle_truth.push_back(v);
        d.dock_truth.push_back({g->dock_position[0], g->dock_position[1], g->dock_position[2]});
      }
    } else if (t == t_fix) {
      auto f = decode<DockFix>(m, rec.file);
      if (f->source < d.fixes.size()) d.fixes[f->source].push_back({f->position_ned[0], f->position_ned[1], f->position_ned[2]});
    } else if (t == t_est) {
      auto e = decode<DockEstimate>(m, rec.file);
      if (e->valid) d.estimates.push_back({e->position[0], e->position[1], e->position[2]});
    } else if (t == t_gs) {
      auto s = decode<GuidanceState>(m, rec.file);
      std::string n(get_string(s->state_name));
      const auto& veh = !d.vehicle_truth.empty() ? d.vehicle_truth : d.vehicle_nav;
      if (n != state_name && !veh.empty()) d.events.push_back({veh.back(), fmt("%6.1f s  ", rec.rel_s(m.log_time)) + n});
      state_name = n;
      Eigen::Vector3d g(s->goal_position[0], s->goal_position[1], s->goal_position[2]);
      if (d.goals.empty() || (d.goals.back() - g).norm() > 0.05) d.goals.push_back(g);
    }
    return true;
  });
  if (d.vehicle_nav.empty() && d.vehicle_truth.empty())
    throw Error(rec.file + ": " + t_nav + " and " + t_truth + " hold no messages");
  plot_trajectory(d, out);
  std::printf("%s: vehicle %zu nav / %zu truth points, fixes %zu/%zu/%zu/%zu, %zu estimates, %zu events\n", out.c_str(),
              d.vehicle_nav.size(), d.vehicle_truth.size(), d.fixes[0].size(), d.fixes[1].size(), d.fixes[2].size(),
              d.fixes[3].size(), d.estimates.size(), d.events.size());
  return 0;
}

// ---- sonar -----------------------------------------------------------------------

// The outline of a detection in the fan: its range x azimuth extent as an annular sector.
std::vector<cv::Point> sector(const FanGeometry& g, const SonarDetection& det) {
  const double re = std::max(det.range_extent, 0.1), ae = std::max(det.azimuth_extent, 0.005);
  const double r0 = std::max(det.range - re / 2, 0.0), r1 = det.range + re / 2;
  const double a0 = det.azimuth - ae / 2, a1 = det.azimuth + ae / 2;
  std::vector<cv::Point> pts;
  const int n = 12;
  for (int i = 0; i <= n; ++i) pts.push_back(g.at(r1, a0 + (a1 - a0) * i / n));
  for (int i = n; i >= 0; --i) pts.push_back(g.at(r0, a0 + (a1 - a0) * i / n));
  return pts;
}

int plot_sonar_cmd(const Recording& rec, const std::string& vns, double at_s, int width, const std::string& out) {
  const std::string t_img = topic_in(vns, topics::kSonarImage), t_det = topic_in(vns, topics::kSonarDetections);
  rec.need<SonarImage>(t_img);
  const bool has_det = rec.find<SonarDetections>(t_det);
  const uint64_t t = rec.at(at_s);
  auto [lt, ping] = nearest<SonarImage>(rec, t_img, t);
  FanGeometry geo;
  cv::Mat img = sonar_fan(*ping, width, &geo);
  std::string note;
  std::shared_ptr<SonarDetections> dets;
  if (has_det) {
    // Detections follow their ping by the detector's latency: look a few seconds around it.
    const uint64_t w = 5'000'000'000ull;
    auto items = read_all<SonarDetections>(rec, t_det, lt > w ? lt - w : 0, lt + w);
    dets = match(items, ping->ping_number, ping->header.stamp_ns, &SonarDetections::ping_number);
    if (!dets) note = "no detections near this ping";
    else if (dets->ping_number != ping->ping_number)
      note = "detections of ping " + std::to_string(dets->ping_number) + " (nearest stamp)";
  } else {
    note = "no " + t_det + " in the recording";
  }
  const cv::Scalar kOther(255, 255, 0), kTracked(80, 255, 80);
  int n_tracked = 0;
  if (dets) {
    for (const auto& det : seq_view(dets->detections)) {
      const bool tr = det.is_tracked;
      n_tracked += tr;
      std::vector<std::vector<cv::Point>> poly{sector(geo, det)};
      cv::polylines(img, poly, true, tr ? kTracked : kOther, tr ? 3 : 1, cv::LINE_AA);
      if (tr) {
        cv::Point2d c = geo.at(det.range + std::max(det.range_extent, 0.1) / 2, det.azimuth);
        char b[96];
        std::snprintf(b, sizeof b, "track %u  %.1f m  %.1f deg  score %.2f", det.track_id, det.range,
                      det.azimuth * 180 / M_PI, det.score);
        text(img, b, cv::Point(static_cast<int>(c.x) + 8, static_cast<int>(c.y) - 6), kTracked, 0.45);
      }
    }
  }
  char line[200];
  std::snprintf(line, sizeof line, "t = %.2f s (asked %.2f s)   %s", rec.rel_s(lt), at_s,
                dets ? (std::to_string(dets->detections._length) + " detections, " + std::to_string(n_tracked) +
                        " tracked, threshold " + fmt("%.0f", dets->threshold))
                           .c_str()
                     : "");
  text(img, line, {10, 42}, cv::Scalar(230, 230, 230), 0.45);
  if (!note.empty()) text(img, note, {10, 62}, cv::Scalar(0, 200, 255), 0.45);
  write_png(img, out);
  if (dets && dets->ping_number == ping->ping_number)
    std::printf("ping %llu at %.2f s: %u detections of this ping, %d tracked\n",
                static_cast<unsigned long long>(ping->ping_number), rec.rel_s(lt), dets->detections._length, n_tracked);
  else
    std::printf("ping %llu at %.2f s: %s\n", static_cast<unsigned long long>(ping->ping_number), rec.rel_s(lt), note.c_str());
  return 0;
}

// ---- camera ----------------------------------------------------------------------

int plot_camera_cmd(const Recording& rec, const std::string& vns, double at_s, int width, const std::string& out) {
  const std::string t_img = topic_in(vns, topics::kCameraImage), t_roi = topic_in(vns, topics::kCameraRoi),
                    t_led = topic_in(vns, topics::kLedDetections), t_mk = topic_in(vns, topics::kMarkerDetections);
  rec.need<Image>(t_img);
  const bool has_roi = rec.find<CameraRoi>(t_roi), has_led = rec.find<LedDetections>(t_led),
             has_mk = rec.find<MarkerDetections>(t_mk);
  const uint64_t t = rec.at(at_s);
  auto [lt, frame] = nearest<Image>(rec, t_img, t);
  cv::Mat pic = camera_picture(*frame);
  if (pic.channels() == 1) cv::cvtColor(pic, pic, cv::COLOR_GRAY2BGR);  // overlays in colour
  const double k = width > 0 && width < pic.cols ? static_cast<double>(width) / pic.cols : 1.0;
  if (k < 1) cv::resize(pic, pic, {width, std::max(1, static_cast<int>(std::lround(pic.rows * k)))}, 0, 0, cv::INTER_AREA);
  // Detections are in full calibrated-image pixels; the frame may be a binned hardware ROI.
  const double bx = std::max<uint32_t>(frame->binning_x, 1), by = std::max<uint32_t>(frame->binning_y, 1);
  auto px = [&](double u, double v) {
    return cv::Point(static_cast<int>(std::lround((u - frame->roi_offset_x) / bx * k)),
                     static_cast<int>(std::lround((v - frame->roi_offset_y) / by * k)));
  };
  const uint64_t w = 5'000'000'000ull;
  const uint64_t from = lt > w ? lt - w : 0, to = lt + w;
  std::vector<std::string> notes;
  const cv::Scalar kRoi(0, 220, 255), kLed(255, 80, 255), kMarker(80, 255, 80);
  if (has_roi) {
    // The ROI the detector used for this frame: the newest one stamped at or before it.
    std::shared_ptr<CameraRoi> roi;
    for (auto& [l, r] : read_all<CameraRoi>(rec, t_roi, from, to))
      if (r->header.stamp_ns <= frame->header.stamp_ns || !roi) roi = r;
    if (roi && roi->valid) {
      cv::rectangle(pic, px(roi->x, roi->y), px(roi->x + roi->width, roi->y + roi->height), kRoi, 2, cv::LINE_AA);
      text(pic, "ROI (sonar " + fmt("%.1f m)", roi->sonar_range), px(roi->x, roi->y) + cv::Point(4, 18), kRoi, 0.5);
    } else {
      notes.push_back(roi ? "ROI not valid (no sonar track)" : "no ROI near this frame");
    }
  } else {
    notes.push_back("no " + t_roi + " in the recording");
  }
  int n_led = 0, n_mk = 0;
  if (has_led) {
    auto items = read_all<LedDetections>(rec, t_led, from, to);
    if (auto leds = match(items, frame->frame_count, frame->header.stamp_ns, &LedDetections::frame_count)) {
      if (leds->frame_count != frame->frame_count) notes.push_back("LEDs of frame " + std::to_string(leds->frame_count));
      for (const auto& l : seq_view(leds->detections)) {
        const int r = std::max(6, static_cast<int>(std::sqrt(std::max(l.area, 1.0) / M_PI) / bx * k) + 4);
        cv::circle(pic, px(l.u, l.v), r, kLed, 2, cv::LINE_AA);
        ++n_led;
      }
    }
  } else {
    notes.push_back("no " + t_led + " in the recording");
  }
  if (has_mk) {
    auto items = read_all<MarkerDetections>(rec, t_mk, from, to);
    if (auto mks = match(items, frame->frame_count, frame->header.stamp_ns, &MarkerDetections::frame_count)) {
      for (const auto& mk : seq_view(mks->markers)) {
        std::vector<std::vector<cv::Point>> poly(1);
        for (int i = 0; i < 4; ++i) poly[0].push_back(px(mk.corners[2 * i], mk.corners[2 * i + 1]));
        cv::polylines(pic, poly, true, kMarker, 2, cv::LINE_AA);
        cv::circle(pic, poly[0][0], 4, kMarker, cv::FILLED, cv::LINE_AA);  // the top-left corner: orientation
        text(pic, "id " + std::to_string(mk.id), poly[0][0] + cv::Point(6, -6), kMarker, 0.5);
        ++n_mk;
      }
    }
  }
  char line[200];
  std::snprintf(line, sizeof line, "frame %llu  t = %.2f s (asked %.2f s)  %ux%u %s   %d LED blobs, %d markers",
                static_cast<unsigned long long>(frame->frame_count), rec.rel_s(lt), at_s, frame->width, frame->height,
                frame->encoding ? frame->encoding : "", n_led, n_mk);
  text(pic, line, {10, 24}, cv::Scalar(240, 240, 240), 0.55);
  int y = 46;
  for (auto& n : notes) text(pic, n, {10, y}, cv::Scalar(0, 200, 255), 0.5), y += 20;
  write_png(pic, out);
  std::printf("%s\n", line);
  return 0;
}

// ---- heave -----------------------------------------------------------------------

struct Series {
  std::vector<double> t, v;
};

// A time-series panel: time [s] across, metres positive down (depth grows downwards).
struct TimePanel {
  cv::Rect r;
  double t0, t1, v0, v1;
  cv::Point px(double t, double v) const {
    return {static_cast<int>(std::lround(r.x + (t - t0) / (t1 - t0) * r.width)),
            static_cast<int>(std::lround(r.y + (v - v0) / (v1 - v0) * r.height))};
  }
};

void draw_panel(cv::Mat& img, const TimePanel& p, const std::string& title, const std::string& ylabel) {
  const cv::Scalar ink(30, 30, 30), grid(225, 225, 225);
  const double st = tick_step(p.t1 - p.t0), sv = tick_step(p.v1 - p.v0);
  for (double t = std::ceil(p.t0 / st) * st; t <= p.t1 + 1e-9; t += st) {
    int x = p.px(t, p.v0).x;
    cv::line(img, {x, p.r.y}, {x, p.r.y + p.r.height}, grid, 1);
    cv::putText(img, tick_label(t), {x - 10, p.r.y + p.r.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  }
  for (double v = std::ceil(p.v0 / sv) * sv; v <= p.v1 + 1e-9; v += sv) {
    int y = p.px(p.t0, v).y;
    cv::line(img, {p.r.x, y}, {p.r.x + p.r.width, y}, grid, 1);
    cv::putText(img, tick_label(v), {p.r.x - 48, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, p.r, ink, 1);
  cv::putText(img, title, {p.r.x, p.r.y - 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  cv::putText(img, ylabel, {p.r.x - 48, p.r.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
}

void draw_series(cv::Mat& img, const TimePanel& p, const Series& s, const cv::Scalar& c, int w) {
  std::vector<cv::Point> pts;
  for (size_t i = 0; i < s.t.size(); ++i) pts.push_back(p.px(s.t[i], s.v[i]));
  cv::Mat layer = img(p.r);
  std::vector<std::vector<cv::Point>> poly{pts};
  for (auto& q : poly[0]) q -= p.r.tl();  // clip to the panel
  cv::polylines(layer, poly, false, c, w, cv::LINE_AA);
}

std::pair<double, double> extent(std::initializer_list<const Series*> ss) {
  double lo = INFINITY, hi = -INFINITY;
  for (auto* s : ss)
    for (double v : s->v)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  const double c = (lo + hi) / 2, h = std::max((hi - lo) / 2 * 1.15, 0.1);
  return {c - h, c + h};
}

double rms(const Series& s, const Series* ref) {
  // RMS about the target when there is one, else the standard deviation.
  if (s.v.empty()) return NAN;
  double mean = 0;
  for (double v : s.v) mean += v;
  mean /= static_cast<double>(s.v.size());
  double q = 0;
  for (size_t i = 0; i < s.v.size(); ++i) {
    double r = ref && i < ref->v.size() ? ref->v[i] : mean;
    q += (s.v[i] - r) * (s.v[i] - r);
  }
  return std::sqrt(q / static_cast<double>(s.v.size()));
}

int plot_heave_cmd(const Recording& rec, const std::string& dns, const std::string& out) {
  const std::string t_ws = topic_in(dns, topics::kWinchStatus), t_truth = topic_in(dns, topics::kGroundTruth);
  const bool has_ws = rec.find<WinchStatus>(t_ws), has_truth = rec.find<GroundTruth>(t_truth);
  if (!has_ws && !has_truth)
    throw Error("no " + t_ws + " or " + t_truth + " in " + rec.file + "; topics are: " + rec.topic_list());
  Series heave, depth, target, truth_depth;
  std::optional<int64_t> s0;
  // Time from the message stamps: simulated time in SIL (the waves' own clock), wall time at sea.
  auto ts = [&](int64_t stamp) {
    if (!s0) s0 = stamp;
    return static_cast<double>(stamp - *s0) * 1e-9;
  };
  rec.r->for_each({{t_ws, t_truth}, {}, {}}, [&](const mcap::MessageView& m) {
    if (m.channel->topic == t_ws) {
      auto w = decode<WinchStatus>(m, rec.file);
      double t = ts(w->header.stamp_ns);
      heave.t.push_back(t), heave.v.push_back(w->platform_heave);
      depth.t.push_back(t), depth.v.push_back(w->component_depth);
      target.t.push_back(t), target.v.push_back(w->target_depth);
    } else {
      auto g = decode<GroundTruth>(m, rec.file);
      double t = ts(g->header.stamp_ns);
      if (!has_ws) heave.t.push_back(t), heave.v.push_back(g->platform_heave);
      truth_depth.t.push_back(t), truth_depth.v.push_back(g->dock_position[2]);
    }
    return true;
  });
  if (heave.t.empty())
    throw Error(rec.file + ": " + (has_ws ? t_ws : t_truth) + " holds no messages");
  const bool from_ws = has_ws;
  if (!from_ws) std::swap(depth, truth_depth);  // the truth is then the only depth there is
  double t1 = 0;
  for (auto* s : {&heave, &depth, &truth_depth})
    if (!s->t.empty()) t1 = std::max(t1, s->t.back());
  t1 = std::max(t1, 1e-3);

  const int W = 1400, H = 900;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar ink(30, 30, 30), cHeave(200, 110, 0), cDepth(0, 80, 220), cTarget(40, 160, 40), cTruth(150, 150, 150);
  cv::putText(img, "heave compensation: " + std::filesystem::path(rec.file).filename().string(), {20, 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.7, ink, 1, cv::LINE_AA);
  auto [h0, h1] = extent({&heave});
  auto [d0, d1] = extent({&depth, &target, &truth_depth});
  TimePanel top{{90, 90, 1260, 300}, 0, t1, h0, h1};
  TimePanel bot{{90, 470, 1260, 330}, 0, t1, d0, d1};
  draw_panel(img, top, std::string("platform heave (") + (from_ws ? t_ws : t_truth) + ")", "[m] down");
  draw_panel(img, bot, "docking component depth", "[m] down");
  draw_series(img, top, heave, cHeave, 2);
  if (!truth_depth.t.empty()) draw_series(img, bot, truth_depth, cTruth, 1);
  if (!target.t.empty()) draw_series(img, bot, target, cTarget, 2);
  draw_series(img, bot, depth, cDepth, 2);
  cv::putText(img, "time [s] (message stamps)", {W / 2 - 90, H - 50}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  int y = H - 20, x = 90;
  auto legend = [&](const cv::Scalar& c, const std::string& s) {
    cv::line(img, {x, y - 4}, {x + 30, y - 4}, c, 2, cv::LINE_AA);
    cv::putText(img, s, {x + 38, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    int base = 0;
    x += 60 + cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width;
  };
  legend(cHeave, "platform heave (std " + fmt("%.3f m)", rms(heave, nullptr)));
  if (from_ws) {
    legend(cDepth, "component depth, pressure sensor (RMS from target " + fmt("%.3f m)", rms(depth, &target)));
    legend(cTarget, "target depth");
    if (!truth_depth.t.empty()) legend(cTruth, "component depth, ground truth");
  } else {
    legend(cDepth, "component depth, ground truth (std " + fmt("%.3f m)", rms(depth, nullptr)));
    cv::putText(img, "no " + t_ws + " recorded: no target depth", {100, 455}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 100, 220), 1, cv::LINE_AA);
  }
  write_png(img, out);
  std::printf("heave from %s, component depth from %s: %zu samples over %.1f s\n", (from_ws ? t_ws : t_truth).c_str(),
              (from_ws ? t_ws : t_truth).c_str(), heave.t.size(), t1);
  return 0;
}

}  // namespace

int cmd_plot(Args a) {
  const char* usage =
      "usage: dockline plot trajectory|heave FILE.mcap -o OUT.png [--ns NS] [--dock-ns NS]\n"
      "       dockline plot sonar|camera FILE.mcap --at SECONDS -o OUT.png [--ns NS] [--width PX]";
  auto out = a.option("-o", "--output");
  const std::string vns = a.option("--ns").value_or("vehicle");
  const std::string dns = a.option("--dock-ns").value_or("dock");
  const double at = a.number("--at", NAN, -1e12, 1e12);
  const int width = static_cast<int>(a.number("--width", 0, 100, 8000));
  a.no_more_options();
  if (!out || a.rest().size() != 2) throw Error(usage);
  const std::string what = a.rest()[0], file = a.rest()[1];
  const bool timed = what == "sonar" || what == "camera";
  if (what != "trajectory" && what != "heave" && !timed) throw Error("unknown plot '" + what + "'\n" + usage);
  if (timed && std::isnan(at)) throw Error("plot " + what + " needs --at SECONDS (from the recording's start)");
  Recording rec(file);
  if (what == "trajectory") return plot_trajectory_cmd(rec, vns, *out);
  if (what == "heave") return plot_heave_cmd(rec, dns, *out);
  if (what == "sonar") return plot_sonar_cmd(rec, vns, at, width ? width : 1000, *out);
  return plot_camera_cmd(rec, vns, at, width ? width : 1600, *out);
}

}  // namespace dockline::cli
