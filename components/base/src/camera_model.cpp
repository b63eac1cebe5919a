#include "dockline/base/camera_model.hpp"

#include <algorithm>
#include <cmath>

namespace dockline {

PinholeCamera PinholeCamera::from_k(const double* k, const double* d, int nd, int width, int height) {
  PinholeCamera c;
  c.width = width, c.height = height;
  c.fx = k[0], c.fy = k[4], c.cx = k[2], c.cy = k[5];
  for (int i = 0; i < std::min(nd, 5); ++i) c.dist[i] = d[i];
  return c;
}

bool PinholeCamera::distorted() const {
  return std::any_of(dist.begin(), dist.end(), [](double x) { return x != 0.0; });
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y(), r2 = x * x + y * y;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d PinholeCamera::undistort_normalized(const Eigen::Vector2d& xd) const {
  if (!distorted()) return xd;
  Eigen::Vector2d x = xd;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  for (int i = 0; i < 20; ++i) {
    const double r2 = x.squaredNorm();
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x.x() * x.y() + p2 * (r2 + 2 * x.x() * x.x());
    const double dy = p1 * (r2 + 2 * x.y() * x.y()) + 2 * p2 * x.x() * x.y();
    const Eigen::Vector2d next((xd.x() - dx) / radial, (xd.y() - dy) / radial);
    if ((next - x).squaredNorm() < 1e-24) return next;
    x = next;
  }
  return x;
}

bool PinholeCamera::project(const Eigen::Vector3d& p, Eigen::Vector2d& px) const {
  if (!(p.z() > 0)) return false;
  const Eigen::Vector2d xd = distort({p.x() / p.z(), p.y() / p.z()});
  px = {fx * xd.x() + cx, fy * xd.y() + cy};
  return true;
}

Eigen::Vector3d PinholeCamera::ray(double u, double v) const {
  const Eigen::Vector2d xn = undistort_normalized({(u - cx) / fx, (v - cy) / fy});
  return {xn.x(), xn.y(), 1.0};
}

Eigen::Vector2d PinholeCamera::undistort_pixel(double u, double v) const {
  const Eigen::Vector3d r = ray(u, v);
  return {fx * r.x() + cx, fy * r.y() + cy};
}

CameraAngles PinholeCamera::angles(double u, double v) const {
  const Eigen::Vector3d r = ray(u, v);
  return {std::atan(r.x()), std::atan(r.y())};
}

Eigen::Vector2d PinholeCamera::pixel(const CameraAngles& a) const {
  Eigen::Vector2d px;
  project({std::tan(a.azimuth), std::tan(a.elevation), 1.0}, px);
  return px;
}

PinholeCamera PinholeCamera::for_image(int x0, int y0, int w, int h, int bx, int by) const {
  bx = std::max(bx, 1), by = std::max(by, 1);
  PinholeCamera c = *this;
  // Image pixel u covers sensor pixels x0 + u*bx .. x0 + u*bx + bx-1; its centre is at
  // x0 + u*bx + (bx-1)/2, so u = (x_sensor - x0 - (bx-1)/2) / bx.
  c.fx = fx / bx, c.fy = fy / by;
  const Eigen::Vector2d pp = ImageWindow{x0, y0, bx, by}.to_image(cx, cy);
  c.cx = pp.x(), c.cy = pp.y();
  c.width = (w > 0 ? w : width - x0) / bx;
  c.height = (h > 0 ? h : height - y0) / by;
  return c;
}

}  // namespace dockline
