#pragma once
// Fitting and using a GP regression model: one call to fit, a plain struct to keep and predict.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "debias/base/enum_names.hpp"
#include "debias/gp/hyperparameters.hpp"

namespace debias::gp {

/// How the model is fitted.
enum class Method {
  Exact,         ///< exact GP on all n points (O(n^3); keep n <= ~5000)
  SubsetOfData,  ///< MATLAB fitrgp's default for n > 2000: hyperparameters by exact GP on a
                 ///< random subset of `subset_size` points; prediction see SubsetPredict
  Vfe,           ///< Titsias VFE/SGPR with `inducing_points` k-means++ inducing inputs
};
/// Prediction after SubsetOfData: exact GP on the subset (what fitrgp does with
/// PredictMethod='exact' on the active set), or VFE on all data with the subset's hyperparameters
/// (a cheap stand-in for fitrgp's full-data iterative 'bcd' solve, which also gives variances).
enum class SubsetPredict { Subset, FullVfe };

/// All fitting options. Defaults are the ones chosen by bench/gp_fit.cpp (results/gp/).
struct GpConfig {
  Method method = Method::Vfe;
  /// m for Vfe (and for SubsetPredict::FullVfe). The inducing inputs are picked from the data by
  /// k-means++ and stay fixed; only the kernel hyperparameters and the noise are optimized.
  int inducing_points = 128;
  int subset_size = 2000;  ///< SubsetOfData subset size (MATLAB's ActiveSetSize)
  SubsetPredict subset_predict = SubsetPredict::Subset;
  /// Vfe only: if > 0 and < n, the hyperparameters maximize the bound on this many random points
  /// (same inducing inputs); the posterior then uses all n points. 0 = all points.
  int hyper_subset = 4000;
  /// Vfe only: if > 0, the restarts search the exact LML on this many random points, and the
  /// bound is maximized from the best of them alone (the bound's own search from fitrgp's start
  /// can stop at sf -> 0 in 16-D). 0 = the restarts search the bound directly.
  int vfe_init_subset = 500;
  int restarts = 3;          ///< number of starts: MATLAB's default start + (restarts-1) random
  int max_iterations = 300;  ///< LBFGS iterations per start
  std::uint64_t seed = 1;    ///< subset, inducing-point and random-start RNG seed
  bool standardize = true;   ///< standardize X per column and y on the training data
  /// Noise lower bound as a fraction of std(y) (MATLAB: 1e-2); sn = floor + exp(theta_n).
  double noise_floor = 1e-2;
  /// Weak log-normal prior on the length scales: log l_d ~ N(log std(x_d), sd^2), added to the
  /// objective so that irrelevant inputs do not run off to l = 1e10. 0 disables it.
  double length_prior_sd = 3.0;
  bool parallel_restarts = true;  ///< restarts as TBB tasks (the answer is the same serially)

  /// Throws debias::InputError naming the bad field.
  void validate() const;
};

/// A fitted model. Everything is stored in standardized units; predict() returns raw units.
/// mean(x*) = y_mean + y_scale * k(basis, x*)^T weights
/// var(x*)  = y_scale^2 * (sf^2 - k^T V k)            (latent f; add noise_variance() for y)
struct GpModel {
  Method method = Method::Vfe;
  Hyperparameters hyper_std;  ///< hyperparameters in standardized units
  Eigen::RowVectorXd x_mean, x_scale;
  double y_mean = 0.0, y_scale = 1.0;
  Eigen::MatrixXd basis;    ///< standardized training inputs (exact/subset) or inducing inputs
  Eigen::VectorXd weights;  ///< mean weight vector
  Eigen::MatrixXd V;        ///< variance matrix (K_y^-1 or K_uu^-1 - Sigma^-1)
  double objective = 0.0;   ///< best LML (or VFE bound) in standardized units, without prior
  long n_train = 0;
  int iterations = 0;   ///< LBFGS iterations of the winning start (diagnostic)
  int evaluations = 0;  ///< objective evaluations of the winning start (diagnostic)

  /// Hyperparameters in raw units (length scales in x units, sf and sn in y units).
  [[nodiscard]] Hyperparameters hyper() const;
  [[nodiscard]] double noise_variance() const;  ///< sn^2 in raw units
  [[nodiscard]] Eigen::VectorXd predict_mean(const Eigen::MatrixXd& Xstar) const;
  /// Predictive mean and latent variance (raw units) of each row of Xstar.
  void predict(const Eigen::MatrixXd& Xstar, Eigen::VectorXd& mean, Eigen::VectorXd& var) const;
};

/// Fits a GP to rows of X and y. Throws debias::InputError on bad sizes or non-finite values.
GpModel fit_gp(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GpConfig& config);

const base::EnumNames<Method>& method_names();
const base::EnumNames<SubsetPredict>& subset_predict_names();
std::string to_string(Method m);
Method method_from_string(const std::string& s);  ///< a spelling of method_names(); InputError otherwise

}  // namespace debias::gp
