#include <cmath>

#include "debias/base/error.hpp"
#include "debias/base/for_blocks.hpp"
#include "debias/gp/kernel.hpp"
#include "debias/gp/model.hpp"

namespace debias::gp {

namespace {
constexpr std::ptrdiff_t kPredictBlock = 1024;  // bounds the basis x block kernel matrix
}

Hyperparameters GpModel::hyper() const {
  Hyperparameters h = hyper_std;
  h.log_length = hyper_std.log_length + x_scale.transpose().array().log().matrix();
  h.log_sf += std::log(y_scale);
  h.log_sn += std::log(y_scale);
  return h;
}

double GpModel::noise_variance() const { return std::exp(2.0 * hyper_std.log_sn) * y_scale * y_scale; }

Eigen::VectorXd GpModel::predict_mean(const Eigen::MatrixXd& Xstar) const {
  Eigen::VectorXd mean, var;
  if (Xstar.cols() != basis.cols())
    throw InputError("gp predict: inputs have " + std::to_string(Xstar.cols()) + " columns, model expects " +
                     std::to_string(basis.cols()));
  mean.resize(Xstar.rows());
  base::for_blocks(Xstar.rows(), kPredictBlock, [&](std::ptrdiff_t i0, std::ptrdiff_t i1) {
    const Eigen::MatrixXd Xs = (Xstar.middleRows(i0, i1 - i0).rowwise() - x_mean).array().rowwise() / x_scale.array();
    mean.segment(i0, i1 - i0) = (se_ard(basis, Xs, hyper_std).transpose() * weights).array() * y_scale + y_mean;
  });
  return mean;
}

void GpModel::predict(const Eigen::MatrixXd& Xstar, Eigen::VectorXd& mean, Eigen::VectorXd& var) const {
  if (Xstar.cols() != basis.cols())
    throw InputError("gp predict: inputs have " + std::to_string(Xstar.cols()) + " columns, model expects " +
                     std::to_string(basis.cols()));
  mean.resize(Xstar.rows());
  var.resize(Xstar.rows());
  const double sf2 = std::exp(2.0 * hyper_std.log_sf);
  base::for_blocks(Xstar.rows(), kPredictBlock, [&](std::ptrdiff_t i0, std::ptrdiff_t i1) {
    const Eigen::MatrixXd Xs = (Xstar.middleRows(i0, i1 - i0).rowwise() - x_mean).array().rowwise() / x_scale.array();
    const Eigen::MatrixXd Ks = se_ard(basis, Xs, hyper_std);
    mean.segment(i0, i1 - i0) = (Ks.transpose() * weights).array() * y_scale + y_mean;
    const Eigen::MatrixXd VK = V * Ks;
    var.segment(i0, i1 - i0) =
        ((sf2 - Ks.cwiseProduct(VK).colwise().sum().transpose().array()).max(0.0)) * (y_scale * y_scale);
  });
}

const base::EnumNames<Method>& method_names() {
  static const base::EnumNames<Method> n{
      {{Method::Exact, {"exact"}}, {Method::SubsetOfData, {"subset"}}, {Method::Vfe, {"vfe"}}}};
  return n;
}
const base::EnumNames<SubsetPredict>& subset_predict_names() {
  static const base::EnumNames<SubsetPredict> n{
      {{SubsetPredict::Subset, {"subset"}}, {SubsetPredict::FullVfe, {"full_vfe"}}}};
  return n;
}
std::string to_string(Method m) { return method_names().to(m); }
Method method_from_string(const std::string& s) { return method_names().parse(s, "gp method"); }

}  // namespace debias::gp
