#include "test_support.hpp"

#include <nanoflann.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace debias::odometry::test {

std::vector<Eigen::Vector3f> read_ply_xyz(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::string line;
  std::size_t vertices = 0;
  int properties = 0;
  bool binary = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      binary = fmt == "binary_little_endian";
    } else if (word == "element") {
      std::string name;
      ls >> name >> vertices;
    } else if (word == "property") {
      std::string type;
      ls >> type;
      if (type != "float") throw std::runtime_error("only float properties: " + path.string());
      ++properties;
    } else if (word == "end_header") {
      break;
    }
  }
  if (!binary || properties < 3) throw std::runtime_error("unsupported PLY: " + path.string());
  std::vector<float> buf(vertices * static_cast<std::size_t>(properties));
  in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size() * 4));
  if (!in) throw std::runtime_error("truncated PLY: " + path.string());
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(vertices);
  for (std::size_t i = 0; i < vertices; ++i) {
    const float* v = &buf[i * static_cast<std::size_t>(properties)];
    if (std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])) pts.emplace_back(v[0], v[1], v[2]);
  }
  return pts;
}

namespace {

struct Cloud {
  const std::vector<Eigen::Vector3f>* pts;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts->size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i](static_cast<int>(d)); }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3>;

struct KeyHash {
  std::size_t operator()(const Eigen::Vector3i& v) const {
    return static_cast<std::size_t>(static_cast<std::uint32_t>(v.x()) * 73856093U ^
                                    static_cast<std::uint32_t>(v.y()) * 19349669U ^
                                    static_cast<std::uint32_t>(v.z()) * 83492791U);
  }
};

}  // namespace

cloud::KeypointCloud simple_keypoints(const std::vector<Eigen::Vector3f>& points, double voxel, int k, double eps_p) {
  std::unordered_map<Eigen::Vector3i, std::size_t, KeyHash> first;
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3i key = (points[i].cast<double>() / voxel).array().floor().cast<int>();
    if (first.emplace(key, i).second) chosen.push_back(i);
  }
  Cloud c{&points};
  Tree tree(3, c, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  cloud::KeypointCloud out;
  out.input_points = points.size();
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  for (std::size_t i : chosen) {
    const std::size_t found = tree.knnSearch(points[i].data(), static_cast<std::size_t>(k), idx.data(), d2.data());
    cloud::Keypoint kp;
    kp.position = points[i];
    if (found >= 5) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t j = 0; j < found; ++j) mean += points[idx[j]].cast<double>();
      mean /= static_cast<double>(found);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t j = 0; j < found; ++j) {
        const Eigen::Vector3d d = points[idx[j]].cast<double>() - mean;
        cov += d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      const Eigen::Vector3d l = eig.eigenvalues().cwiseMax(1e-12);
      kp.normal = eig.eigenvectors().col(0).cast<float>();
      kp.planarity = static_cast<float>(l.sum() / l(0));
      if (kp.planarity > eps_p) kp.flags |= cloud::kPlanar;
    }
    out.points.push_back(kp);
  }
  return out;
}

namespace {

struct Box {
  Eigen::Vector3d lo, hi;
};

// Ray / axis-aligned box (slab test): distance to entry and the outward normal there.
bool intersect(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t_hit,
               Eigen::Vector3d& n_hit) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d(a)) < 1e-12) {
      if (o(a) < b.lo(a) || o(a) > b.hi(a)) return false;
      continue;
    }
    double ta = (b.lo(a) - o(a)) / d(a), tb = (b.hi(a) - o(a)) / d(a);
    double s = -1.0;
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box
  t_hit = t0;
  n_hit = Eigen::Vector3d::Zero();
  n_hit(axis) = sign;
  return true;
}

std::vector<Box> box_world() {
  std::vector<Box> w;
  w.push_back({{-100, -50, -2.73}, {250, 50, -1.73}});  // ground, sensor 1.73 m above
  w.push_back({{-100, 9, -1.73}, {250, 10, 6}});        // left facade
  w.push_back({{-100, -10, -1.73}, {250, -9, 6}});      // right facade
  w.push_back({{150, -10, -1.73}, {151, 10, 6}});       // far end
  for (int i = -8; i < 30; ++i) {                       // posts every 7 m, alternating sides and sizes
    const double x = 7.0 * i + (i % 3) * 1.3;
    const double y = (i % 2 == 0) ? 6.5 : -6.0;
    const double s = 0.3 + 0.1 * (i % 4);
    w.push_back({{x, y, -1.73}, {x + s, y + s, 1.5 + 0.3 * (i % 5)}});
  }
  w.push_back({{20, 3, -1.73}, {24, 5, 0.5}});    // a parked van
  w.push_back({{45, -5, -1.73}, {49, -3, 0.0}});  // a parked car
  return w;
}

}  // namespace

cloud::KeypointCloud box_world_scan(const geometry::Mat4& T_w_s, double time_span, const geometry::Vec6& velocity,
                                    int azimuth_steps) {
  static const std::vector<Box> world = box_world();
  cloud::KeypointCloud out;
  out.has_times = time_span > 0.0;
  constexpr int kRings = 32;
  for (int a = 0; a < azimuth_steps; ++a) {
    const double frac = static_cast<double>(a) / azimuth_steps;
    const double t = out.has_times ? -time_span * (1.0 - frac) : 0.0;
    // T_w_s(t) = T_w_s exp(-t varpi^) for T_{t,0} = exp(t varpi^) T_{k,0}.
    const geometry::Mat4 T = out.has_times ? geometry::Mat4(T_w_s * geometry::se3_exp(-t * velocity)) : T_w_s;
    const Eigen::Matrix3d C = T.topLeftCorner<3, 3>();
    const Eigen::Vector3d o = T.topRightCorner<3, 1>();
    const double az = 2.0 * M_PI * frac;
    for (int r = 0; r < kRings; ++r) {
      const double el = (-24.0 + 26.0 * r / (kRings - 1)) * M_PI / 180.0;
      const Eigen::Vector3d ds(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Eigen::Vector3d dw = C * ds;
      double best = 80.0;
      Eigen::Vector3d nbest = Eigen::Vector3d::Zero();
      for (const Box& b : world) {
        double th = 0.0;
        Eigen::Vector3d nh;
        if (intersect(b, o, dw, th, nh) && th < best) {
          best = th;
          nbest = nh;
        }
      }
      if (nbest.isZero()) continue;
      cloud::Keypoint kp;
      kp.position = (best * ds).cast<float>();
      kp.normal = (C.transpose() * nbest).cast<float>();
      kp.planarity = 1000.0F;
      kp.flags = cloud::kPlanar;
      kp.time = static_cast<float>(t);
      out.points.push_back(kp);
    }
  }
  out.input_points = out.points.size();
  return out;
}

}  // namespace debias::odometry::test
