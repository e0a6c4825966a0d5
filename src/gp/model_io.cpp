#include "debias/gp/model_io.hpp"

#include "debias/base/error.hpp"

namespace debias::gp {

namespace {
constexpr int kFormat = 1;

std::vector<double> as_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Eigen::VectorXd column(const io::H5Store& store, const std::string& path) {
  const io::RowMatrixXd m = store.read_matrix(path);
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}
}  // namespace

void save_model(io::H5Store& store, const std::string& group, const GpModel& model) {
  const std::string g = group + "/";
  store.write(g + "basis", io::RowMatrixXd(model.basis), {"standardized x", "none", ""});
  store.write(g + "weights", as_vector(model.weights), {"standardized y / kernel", "none", ""});
  store.write(g + "V", io::RowMatrixXd(model.V), {"1 / kernel", "none", ""});
  store.write(g + "log_length", as_vector(model.hyper_std.log_length), {"log standardized x", "none", ""});
  store.write(g + "x_mean", as_vector(model.x_mean.transpose()), {"x", "none", ""});
  store.write(g + "x_scale", as_vector(model.x_scale.transpose()), {"x", "none", ""});
  store.set_attribute(group, "method", to_string(model.method));
  store.set_attribute(group, "format", static_cast<double>(kFormat));
  store.set_attribute(group, "log_sf", model.hyper_std.log_sf);
  store.set_attribute(group, "log_sn", model.hyper_std.log_sn);
  store.set_attribute(group, "y_mean", model.y_mean);
  store.set_attribute(group, "y_scale", model.y_scale);
  store.set_attribute(group, "objective", model.objective);
  store.set_attribute(group, "n_train", static_cast<double>(model.n_train));
}

GpModel load_model(const io::H5Store& store, const std::string& group) {
  const std::string where = store.path().string() + ":" + group;
  if (!store.exists(group)) throw InputError(where + ": no such GP model");
  if (static_cast<int>(store.double_attribute(group, "format")) != kFormat)
    throw InputError(where + ": unknown model format");
  const std::string g = group + "/";
  GpModel m;
  m.method = method_from_string(store.string_attribute(group, "method"));
  m.hyper_std.log_sf = store.double_attribute(group, "log_sf");
  m.hyper_std.log_sn = store.double_attribute(group, "log_sn");
  m.y_mean = store.double_attribute(group, "y_mean");
  m.y_scale = store.double_attribute(group, "y_scale");
  m.objective = store.double_attribute(group, "objective");
  m.n_train = static_cast<long>(store.double_attribute(group, "n_train"));
  m.basis = store.read_matrix(g + "basis");
  m.weights = column(store, g + "weights");
  m.V = store.read_matrix(g + "V");
  m.hyper_std.log_length = column(store, g + "log_length");
  m.x_mean = column(store, g + "x_mean").transpose();
  m.x_scale = column(store, g + "x_scale").transpose();
  const Eigen::Index k = m.basis.rows(), D = m.basis.cols();
  if (m.weights.size() != k || m.V.rows() != k || m.V.cols() != k || m.hyper_std.log_length.size() != D ||
      m.x_mean.size() != D || m.x_scale.size() != D)
    throw InputError(where + ": inconsistent GP model shapes");
  return m;
}

GpModel load_model(const std::filesystem::path& path, const std::string& group) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such model file");
  return load_model(io::H5Store(path, io::H5Store::Mode::kRead), group);
}

}  // namespace debias::gp
