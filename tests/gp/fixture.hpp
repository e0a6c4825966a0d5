#pragma once
// Reader for the sklearn reference fixtures written by scripts/gp_fixtures.py.
#include <Eigen/Core>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include "debias/gp/hyperparameters.hpp"

namespace debias::gp::test {

struct Fixture {
  std::map<std::string, Eigen::MatrixXd> m;
  const Eigen::MatrixXd& operator[](const std::string& k) const { return m.at(k); }
  Eigen::VectorXd vec(const std::string& k) const {
    const auto& a = m.at(k);
    return Eigen::Map<const Eigen::VectorXd>(a.data(), a.size());
  }
  double scalar(const std::string& k) const { return m.at(k)(0, 0); }
};

inline Fixture load_fixture(const std::string& file, const std::string& dir = DEBIAS_SOURCE_DIR "/tests/gp/fixtures") {
  std::ifstream in(dir + "/" + file);
  if (!in) throw std::runtime_error("cannot open fixture " + file);
  Fixture f;
  std::string name;
  Eigen::Index r = 0, c = 0;
  while (in >> name >> r >> c) {
    Eigen::MatrixXd a(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < c; ++j) in >> a(i, j);
    f.m[name] = a;
  }
  return f;
}

/// sklearn's theta = [log sf^2, log l_1..D, log sn^2] -> ours.
inline Hyperparameters from_sklearn(const Eigen::VectorXd& t) {
  Hyperparameters h;
  const Eigen::Index d = t.size() - 2;
  h.log_sf = 0.5 * t(0);
  h.log_length = t.segment(1, d);
  h.log_sn = 0.5 * t(d + 1);
  return h;
}
/// Our gradient [d/dlog l, d/dlog sf, d/dlog sn] -> sklearn's order and parameters.
inline Eigen::VectorXd grad_to_sklearn(const Eigen::VectorXd& g) {
  const Eigen::Index d = g.size() - 2;
  Eigen::VectorXd s(g.size());
  s(0) = 0.5 * g(d);
  s.segment(1, d) = g.head(d);
  s(d + 1) = 0.5 * g(d + 1);
  return s;
}

}  // namespace debias::gp::test
