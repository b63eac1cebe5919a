#include "plot_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "dockline/base/error.hpp"

namespace dockline::cli {

namespace {

const cv::Scalar kInk(30, 30, 30), kGrid(225, 225, 225), kTruth(20, 20, 20), kNav(150, 150, 150), kDock(40, 160, 40),
    kEst(200, 170, 0), kGoal(120, 60, 160);
const cv::Scalar kFix[4] = {cv::Scalar(0, 140, 255), cv::Scalar(220, 80, 0), cv::Scalar(200, 0, 200), cv::Scalar(0, 0, 220)};
const char* kFixName[4] = {"FLS only", "FLS-FLC", "ArUco", "EM"};

// One panel: world coordinates (a horizontal, b vertical) mapped into a rectangle.
struct Panel {
  cv::Rect r;
  double a0, a1, b0, b1;  // ranges
  bool b_down;            // b grows downwards on screen (depth)
  cv::Point to_px(double a, double b) const {
    const double x = r.x + (a - a0) / (a1 - a0) * r.width;
    const double y = b_down ? r.y + (b - b0) / (b1 - b0) * r.height : r.y + r.height - (b - b0) / (b1 - b0) * r.height;
    return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))};
  }
  bool inside(double a, double b) const { return a >= a0 && a <= a1 && b >= b0 && b <= b1; }
};

void axes(cv::Mat& img, const Panel& p, const std::string& title, const std::string& alabel, const std::string& blabel) {
  cv::rectangle(img, p.r, kInk, 1);
  auto label = [&](const std::string& s, cv::Point at, double scale = 0.4) {
    cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1, cv::LINE_AA);
  };
  const double sa = tick_step(p.a1 - p.a0), sb = tick_step(p.b1 - p.b0);
  for (double a = std::ceil(p.a0 / sa) * sa; a <= p.a1 + 1e-9; a += sa) {
    cv::Point q = p.to_px(a, p.b0);
    cv::line(img, {q.x, p.r.y}, {q.x, p.r.y + p.r.height}, kGrid, 1);
    label(tick_label(a), {q.x - 8, p.r.y + p.r.height + 14});
  }
  for (double b = std::ceil(p.b0 / sb) * sb; b <= p.b1 + 1e-9; b += sb) {
    cv::Point q = p.to_px(p.a0, b);
    cv::line(img, {p.r.x, q.y}, {p.r.x + p.r.width, q.y}, kGrid, 1);
    label(tick_label(b), {p.r.x - 34, q.y + 4});
  }
  cv::rectangle(img, p.r, kInk, 1);
  label(title, {p.r.x, p.r.y - 8}, 0.5);
  label(alabel, {p.r.x + p.r.width / 2 - 30, p.r.y + p.r.height + 30});
  label(blabel, {p.r.x - 60, p.r.y + p.r.height / 2});
}

}  // namespace

double tick_step(double span) {
  const double raw = span / 6, p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

std::string tick_label(double v) { return fmt("%g", std::abs(v) < 1e-9 ? 0.0 : v); }

void plot_trajectory(const TrajectoryData& d, const std::string& path) {
  if (d.vehicle_truth.empty() && d.vehicle_nav.empty()) throw Error("plot: no vehicle positions to draw");
  const std::vector<Eigen::Vector3d>& veh = d.vehicle_truth.empty() ? d.vehicle_nav : d.vehicle_truth;
  Eigen::Vector3d dock = !d.dock_truth.empty() ? d.dock_truth.back() : !d.estimates.empty() ? d.estimates.back() : veh.back();
  // Side views run along the approach: horizontal distance from the dock, signed so the
  // start is negative (the paper's figures look along the approach).
  const Eigen::Vector2d start = veh.front().head<2>();
  Eigen::Vector2d axis = (dock.head<2>() - start);
  axis = axis.norm() > 1e-6 ? axis.normalized() : Eigen::Vector2d(1, 0);
  auto along = [&](const Eigen::Vector3d& p) { return (p.head<2>() - dock.head<2>()).dot(axis); };

  const int W = 1400, H = 1000;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, d.title, {20, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.7, kInk, 1, cv::LINE_AA);

  // Extents of the full view.
  double n0 = dock.x(), n1 = dock.x(), e0 = dock.y(), e1 = dock.y(), z1 = dock.z() + 1, s0 = 0;
  for (auto& p : veh) {
    n0 = std::min(n0, p.x()), n1 = std::max(n1, p.x()), e0 = std::min(e0, p.y()), e1 = std::max(e1, p.y());
    z1 = std::max(z1, p.z() + 0.5), s0 = std::min(s0, along(p));
  }
  auto pad = [](double& lo, double& hi, double min_span) {
    double c = (lo + hi) / 2, h = std::max((hi - lo) / 2 * 1.1, min_span / 2);
    lo = c - h, hi = c + h;
  };
  pad(n0, n1, 10), pad(e0, e1, 10);
  // Keep metres square in the top view.
  const double span = std::max(n1 - n0, e1 - e0);
  pad(n0, n1, span), pad(e0, e1, span);
  Panel top{{90, 70, 560, 560}, e0, e1, n0, n1, false};
  Panel side{{760, 70, 600, 300}, s0 - 2, 3, 0, std::ceil(z1), true};
  // Close-up of the terminal phase: 4 m around the dock.
  Panel top_z{{760, 460, 290, 290}, dock.y() - 3, dock.y() + 3, dock.x() - 3, dock.x() + 3, false};
  Panel side_z{{1090, 460, 280, 290}, -3.5, 1.5, dock.z() - 1.5, dock.z() + 2.0, true};
  axes(img, top, "top view", "east [m]", "north [m]");
  axes(img, side, "side view along the approach", "distance from the dock along the approach [m]", "depth [m]");
  axes(img, top_z, "terminal phase, top", "east [m]", "north");
  axes(img, side_z, "terminal phase, side", "along approach [m]", "depth");

  using Proj = std::function<std::pair<double, double>(const Eigen::Vector3d&)>;
  const Proj ptop = [](const Eigen::Vector3d& p) { return std::make_pair(p.y(), p.x()); };
  const Proj pside = [&](const Eigen::Vector3d& p) { return std::make_pair(along(p), p.z()); };
  struct View {
    const Panel* p;
    Proj f;
  };
  const View views[4] = {{&top, ptop}, {&side, pside}, {&top_z, ptop}, {&side_z, pside}};
  for (auto& v : views) {
    const Panel& P = *v.p;
    cv::Mat roi = img(P.r);
    cv::Mat layer = img.clone();
    auto dot = [&](const Eigen::Vector3d& q, const cv::Scalar& c, int r) {
      auto [a, b] = v.f(q);
      if (P.inside(a, b)) cv::circle(layer, P.to_px(a, b), r, c, cv::FILLED, cv::LINE_AA);
    };
    auto path_line = [&](const std::vector<Eigen::Vector3d>& pts, const cv::Scalar& c, int w) {
      for (size_t i = 1; i < pts.size(); ++i) {
        auto [a0, b0] = v.f(pts[i - 1]);
        auto [a1, b1] = v.f(pts[i]);
        if (P.inside(a0, b0) && P.inside(a1, b1)) cv::line(layer, P.to_px(a0, b0), P.to_px(a1, b1), c, w, cv::LINE_AA);
      }
    };
    for (int s = 0; s < 4; ++s)
      for (auto& q : d.fixes[s]) dot(q, kFix[s], 2);
    path_line(d.estimates, kEst, 1);
    path_line(d.vehicle_nav, kNav, 1);
    path_line(veh, kTruth, 2);
    for (auto& g : d.goals) {
      auto [a, b] = v.f(g);
      if (P.inside(a, b)) cv::drawMarker(layer, P.to_px(a, b), kGoal, cv::MARKER_TILTED_CROSS, 7, 1, cv::LINE_AA);
    }
    for (auto& q : d.dock_truth) dot(q, kDock, 2);
    auto [da, db] = v.f(dock);
    if (P.inside(da, db)) cv::drawMarker(layer, P.to_px(da, db), kDock, cv::MARKER_DIAMOND, 14, 2, cv::LINE_AA);
    layer(P.r).copyTo(roi);
  }
  // Legend.
  int y = 800;
  auto legend = [&](const cv::Scalar& c, const std::string& s, bool line) {
    if (line) cv::line(img, {100, y - 4}, {130, y - 4}, c, 2, cv::LINE_AA);
    else cv::circle(img, {115, y - 4}, 4, c, cv::FILLED, cv::LINE_AA);
    cv::putText(img, s, {140, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, cv::LINE_AA);
    y += 22;
  };
  legend(kTruth, "vehicle (ground truth)", true);
  legend(kNav, "vehicle (its navigation)", true);
  legend(kEst, "dock estimate (tracker)", true);
  for (int s = 0; s < 4; ++s) legend(kFix[s], std::string("dock fix: ") + kFixName[s] + " (" + std::to_string(d.fixes[s].size()) + ")", false);
  legend(kDock, "docking component (ground truth)", false);
  legend(kGoal, "guidance goal points", false);
  int ey = 800;
  for (auto& [p, name] : d.events) {
    if (ey > H - 10) break;
    cv::putText(img, name, {460, ey}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
    ey += 16;
  }
  if (!cv::imwrite(path, img)) throw Error("cannot write " + path);
}

}  // namespace dockline::cli
