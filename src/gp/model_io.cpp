#include "debias/gp/model_io.hpp"

#include <H5Cpp.h>

#include <cerrno>
#include <memory>
#include <vector>

#include "debias/io/error.hpp"
#include "debias/io/hdf5_exit.hpp"

namespace debias::gp {

namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr int kFormat = 1;

void put_units(H5::H5Object& obj, const std::string& units) {
  const H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
  obj.createAttribute("units", str, H5::DataSpace(H5S_SCALAR)).write(str, units);
}

void write_matrix(H5::Group& g, const std::string& name, const RowMatrix& m, const std::string& units) {
  const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
  if (m.size() > 0) ds.write(m.data(), H5::PredType::NATIVE_DOUBLE);
  put_units(ds, units);
}
void write_vector(H5::Group& g, const std::string& name, const Eigen::VectorXd& v, const std::string& units) {
  const hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
  if (v.size() > 0) ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  put_units(ds, units);
}
void put_double(H5::Group& g, const std::string& name, double v) {
  g.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_DOUBLE, &v);
}

double get_double(const H5::Group& g, const std::string& name) {
  double v = 0;
  g.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}
RowMatrix read_matrix(const H5::Group& g, const std::string& name, const std::string& where) {
  H5::DataSet ds = g.openDataSet(name);
  H5::DataSpace sp = ds.getSpace();
  hsize_t dims[2] = {0, 1};
  const int rank = sp.getSimpleExtentNdims();
  if (rank < 1 || rank > 2) throw InputError(where + "/" + name + ": expected a vector or matrix");
  sp.getSimpleExtentDims(dims);
  RowMatrix m(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(rank == 2 ? dims[1] : 1));
  if (m.size() > 0) ds.read(m.data(), H5::PredType::NATIVE_DOUBLE);
  return m;
}

// Opens every component of an absolute or relative group path, creating missing ones.
H5::Group open_path(H5::H5File& file, const std::string& group, bool create) {
  H5::Group g = file.openGroup("/");
  std::string part;
  std::string sofar;
  auto step = [&](const std::string& name) {
    sofar += "/" + name;
    const htri_t exists = H5Lexists(g.getId(), name.c_str(), H5P_DEFAULT);
    if (exists < 0) throw H5::Exception("H5Lexists", "cannot look up " + sofar);
    if (exists > 0) {
      g = g.openGroup(name);
    } else if (create) {
      g = g.createGroup(name);
    } else {
      throw InputError(file.getFileName() + ": no group " + sofar);
    }
  };
  for (char c : group) {
    if (c == '/') {
      if (!part.empty()) step(part);
      part.clear();
    } else {
      part += c;
    }
  }
  if (!part.empty()) step(part);
  return g;
}

// Why a write failed, in words that say what to do: a full disk is the common cause.
std::string write_failure(const std::filesystem::path& path, const std::string& detail) {
  const int err = errno;
  std::error_code ec;
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const auto space = std::filesystem::space(dir, ec);
  const bool full = err == ENOSPC || err == EDQUOT || (!ec && space.available < (std::uintmax_t{1} << 20));
  return detail + (full ? ": no space left on the device of '" + dir.string() + "'; free some space and rerun" : "");
}
}  // namespace

void save_model(const std::filesystem::path& path, const std::string& group, const GpModel& model) {
  errno = 0;
  try {
    H5::Exception::dontPrint();
    // Held by pointer: a file whose close fails is abandoned, not closed again (hdf5_exit.hpp).
    auto owned =
        std::make_unique<H5::H5File>(path.string(), std::filesystem::exists(path) ? H5F_ACC_RDWR : H5F_ACC_TRUNC);
    H5::H5File& file = *owned;
    // Replace an older model of the same name.
    const auto slash = group.find_last_not_of('/');
    const std::string trimmed = group.substr(0, slash + 1);
    const auto cut = trimmed.find_last_of('/');
    const std::string parent_path = cut == std::string::npos ? "" : trimmed.substr(0, cut);
    const std::string leaf = cut == std::string::npos ? trimmed : trimmed.substr(cut + 1);
    if (leaf.empty()) throw InputError(path.string() + ": model group name is empty");
    H5::Group parent = open_path(file, parent_path, true);
    if (H5Lexists(parent.getId(), leaf.c_str(), H5P_DEFAULT) > 0) parent.unlink(leaf);
    H5::Group g = parent.createGroup(leaf);

    const H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
    g.createAttribute("method", str, H5::DataSpace(H5S_SCALAR)).write(str, to_string(model.method));
    put_double(g, "format", kFormat);
    put_double(g, "log_sf", model.hyper_std.log_sf);
    put_double(g, "log_sn", model.hyper_std.log_sn);
    put_double(g, "y_mean", model.y_mean);
    put_double(g, "y_scale", model.y_scale);
    put_double(g, "objective", model.objective);
    put_double(g, "n_train", static_cast<double>(model.n_train));
    write_matrix(g, "basis", model.basis, "standardized x");
    write_vector(g, "weights", model.weights, "standardized y / kernel");
    write_matrix(g, "V", model.V, "1 / kernel");
    write_vector(g, "log_length", model.hyper_std.log_length, "log standardized x");
    write_vector(g, "x_mean", model.x_mean.transpose(), "x");
    write_vector(g, "x_scale", model.x_scale.transpose(), "x");
    // Closed here, not by the destructor, which would swallow a failed final write.
    g.close();
    parent.close();
    try {
      file.close();
    } catch (const H5::Exception&) {
      (void)owned.release();
      io::hdf5_file_abandoned() = true;
      throw;
    }
  } catch (const H5::Exception& e) {
    throw InputError(path.string() + ": cannot write GP model " + group + ": " + write_failure(path, e.getDetailMsg()));
  }
}

GpModel load_model(const std::filesystem::path& path, const std::string& group) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such model file");
  const std::string where = path.string() + ":" + group;
  try {
    H5::Exception::dontPrint();
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    const H5::Group g = open_path(file, group, false);
    GpModel m;
    std::string method;
    const H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
    g.openAttribute("method").read(str, method);
    m.method = method_from_string(method);
    if (static_cast<int>(get_double(g, "format")) != kFormat) throw InputError(where + ": unknown model format");
    m.hyper_std.log_sf = get_double(g, "log_sf");
    m.hyper_std.log_sn = get_double(g, "log_sn");
    m.y_mean = get_double(g, "y_mean");
    m.y_scale = get_double(g, "y_scale");
    m.objective = get_double(g, "objective");
    m.n_train = static_cast<long>(get_double(g, "n_train"));
    m.basis = read_matrix(g, "basis", where);
    m.weights = read_matrix(g, "weights", where).col(0);
    m.V = read_matrix(g, "V", where);
    m.hyper_std.log_length = read_matrix(g, "log_length", where).col(0);
    m.x_mean = read_matrix(g, "x_mean", where).col(0).transpose();
    m.x_scale = read_matrix(g, "x_scale", where).col(0).transpose();
    const Eigen::Index k = m.basis.rows(), D = m.basis.cols();
    if (m.weights.size() != k || m.V.rows() != k || m.V.cols() != k || m.hyper_std.log_length.size() != D ||
        m.x_mean.size() != D || m.x_scale.size() != D)
      throw InputError(where + ": inconsistent GP model shapes");
    return m;
  } catch (const H5::Exception& e) {
    throw InputError(where + ": cannot read GP model (" + e.getDetailMsg() +
                     "): the file is damaged or not a debias model; delete it to retrain");
  }
}

}  // namespace debias::gp
