#include "debias/odometry/laser_calibration.hpp"

#include <Eigen/LU>
#include <cmath>

#include "debias/cloud/keypoint.hpp"
#include "debias/odometry/registration.hpp"

namespace debias::odometry {

using namespace geometry;

namespace {

// The ray e_r and the elevation direction e_theta of a sensor-frame point; false on the axis.
bool ray_directions(const Vec3& p, double& rho, Vec3& e_r, Vec3& e_theta) {
  const double horizontal = p.head<2>().norm();
  rho = p.norm();
  if (rho <= 0.0 || horizontal <= 0.0) return false;
  e_r = p / rho;
  const double sin_el = p.z() / rho, cos_el = horizontal / rho;
  e_theta = Vec3(-sin_el * p.x() / horizontal, -sin_el * p.y() / horizontal, cos_el);
  return true;
}

}  // namespace

LaserCalibration::LaserCalibration(const OdometryConfig& config) : config_(config) {}

Vec3 LaserCalibration::corrected(const Vec3& p, std::uint16_t laser) const {
  if (laser >= errors_.size()) return p;
  double rho = 0.0;
  Vec3 e_r, e_theta;
  if (!ray_directions(p, rho, e_r, e_theta)) return p;
  const LaserError& x = errors_[laser];
  return p + rho * x.elevation * e_theta - x.range * e_r;
}

void LaserCalibration::add_frame(const std::vector<Sample>& samples, const std::vector<Correspondence>& matches,
                                 const Mat4& T, const Vec6& varpi, bool continuous, double gm_scale, double min_range) {
  const GemanMcClure loss(gm_scale);
  const Mat4 Tinv = se3_inverse(T);
  for (const Correspondence& c : matches) {
    if (!c.planar) continue;
    const Sample& s = samples[c.sample];
    if (s.laser == cloud::kUnknownLaser) continue;
    double rho = 0.0;
    Vec3 e_r, e_theta;
    if (!ray_directions(s.p, rho, e_r, e_theta) || rho < min_range) continue;
    const Mat4 Ti = continuous ? se3_inverse(pose_at(T, varpi, s.t)) : Tinv;
    const Vec3 e = c.q - (Ti.topLeftCorner<3, 3>() * s.p + Ti.topRightCorner<3, 1>());
    const double r = c.n.dot(e);
    const double u = r / (config_.plane_sigma * c.sigma_scale);
    const double w = loss.weight(u * u);
    const Vec3 n_s = Ti.topLeftCorner<3, 3>().transpose() * c.n;
    const Eigen::Vector2d a(rho * n_s.dot(e_theta), -n_s.dot(e_r));
    if (s.laser >= equations_.size()) {
      equations_.resize(s.laser + 1U);
      errors_.resize(s.laser + 1U);
    }
    const LaserError& x = errors_[s.laser];
    const double r0 = r + a.x() * x.elevation + a.y() * x.range;
    equations_[s.laser].A += w * a * a.transpose();
    equations_[s.laser].b += w * r0 * a;
  }
  ++frames_;
}

void LaserCalibration::add_equations(const std::vector<Equations>& other) {
  if (other.size() > equations_.size()) {
    equations_.resize(other.size());
    errors_.resize(other.size());
  }
  for (std::size_t l = 0; l < other.size(); ++l) {
    equations_[l].A += other[l].A;
    equations_[l].b += other[l].b;
  }
}

void LaserCalibration::set_errors(const std::vector<LaserError>& errors) {
  errors_ = errors;
  if (equations_.size() < errors_.size()) equations_.resize(errors_.size());
}

void LaserCalibration::update() {
  const double info = 1.0 / (config_.laser_calibration_noise * config_.laser_calibration_noise);
  Eigen::Matrix2d prior = Eigen::Matrix2d::Zero();
  prior(0, 0) = 1.0 / (config_.laser_calibration_elevation_sigma * config_.laser_calibration_elevation_sigma);
  prior(1, 1) = 1.0 / (config_.laser_calibration_range_sigma * config_.laser_calibration_range_sigma);
  for (std::size_t l = 0; l < equations_.size(); ++l) {
    const Eigen::Vector2d x = (info * equations_[l].A + prior).ldlt().solve(info * equations_[l].b);
    if (!x.allFinite()) continue;
    errors_[l] = {x.x(), x.y()};
  }
  if (config_.laser_calibration_centered) remove_shared_elevation();
}

void LaserCalibration::remove_shared_elevation() {
  double weighted = 0.0, total = 0.0;
  for (std::size_t l = 0; l < equations_.size(); ++l) {
    weighted += equations_[l].A(0, 0) * errors_[l].elevation;
    total += equations_[l].A(0, 0);
  }
  if (total <= 0.0) return;
  const double shared = weighted / total;
  for (std::size_t l = 0; l < equations_.size(); ++l)
    if (equations_[l].A(0, 0) > 0.0) errors_[l].elevation -= shared;
}

}  // namespace debias::odometry
