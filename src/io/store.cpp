#include "debias/io/store.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cerrno>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/io/hdf5_exit.hpp"
#include "debias/version.hpp"

namespace debias::io {
namespace {

// HDF5 objects are not safe to share between threads even in a thread-safe build; all calls
// on one process go through this lock (HDF5 serializes internally anyway).
std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex m;
  return m;
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

// The C API reports failure by a negative return; it becomes an exception like the C++ API's,
// so that no failed call's result is used.
herr_t checked(herr_t status, const char* function) {
  if (status < 0) throw H5::Exception(function, std::string(function) + " failed");
  return status;
}

bool link_exists(hid_t loc, const std::string& path) {
  // H5Lexists needs every intermediate link to exist, so walk the path.
  std::string cur;
  for (const auto& part : split_path(path)) {
    cur += "/" + part;
    if (checked(H5Lexists(loc, cur.c_str(), H5P_DEFAULT), "H5Lexists") == 0) return false;
  }
  return true;
}

void delete_link(hid_t loc, const std::string& path) {
  if (link_exists(loc, path)) checked(H5Ldelete(loc, path.c_str(), H5P_DEFAULT), "H5Ldelete");
}

// Below this much free space a failed write is reported as a full disk.
constexpr std::uintmax_t kLowSpaceBytes = std::uintmax_t{256} << 10;

std::uintmax_t free_bytes(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto info = std::filesystem::space(dir.empty() ? "." : dir, ec);
  return ec ? std::numeric_limits<std::uintmax_t>::max() : info.available;
}

std::string mebibytes(std::uintmax_t bytes) {
  std::ostringstream os;
  os.precision(3);
  os << static_cast<double>(bytes) / (1024.0 * 1024.0) << " MiB";
  return os.str();
}

}  // namespace

struct H5Store::Impl {
  std::filesystem::path path;
  std::unique_ptr<H5::H5File> file;  // never null while is_open
  Mode mode;
  bool is_open = false;
  bool writing = false;    // kWrite and not yet published
  bool published = false;  // kWrite: committed, closed

  // A writer fills a new file under this name and renames it over `path` when complete (HDF5
  // gives no crash consistency: a file being written when the process dies is usually unreadable).
  [[nodiscard]] std::filesystem::path working_path() const { return path.string() + ".writing"; }
  [[nodiscard]] std::filesystem::path folder() const {
    return path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  }

  /// Runs `body`, turning every HDF5 and file-system failure into an InputError that names the
  /// file, the object and what to do: H5::Exception does not derive from std::exception, and
  /// one escaping to main would end the process with std::terminate.
  template <typename F>
  decltype(auto) guard(const std::string& action, const std::string& object, F&& body) const {
    errno = 0;  // a write that fails for lack of space leaves ENOSPC here
    try {
      return body();
    } catch (const H5::Exception& e) {
      fail(action, object, e.getDetailMsg());
    } catch (const std::filesystem::filesystem_error& e) {
      fail(action, object, e.code().message());
    }
  }

  [[noreturn]] void fail(const std::string& action, const std::string& object, const std::string& detail) const {
    const int err = errno;
    std::string msg = "HDF5 store '" + path.string() + "': cannot " + action;
    if (!object.empty()) msg += " '" + object + "'";
    msg += " (" + detail + ")";
    if (!writing) {
      throw InputError(msg + ": the file is damaged or not written by debias; delete it to recompute its stages");
    }
    const auto free = free_bytes(folder());
    if (err == ENOSPC || err == EDQUOT || free < kLowSpaceBytes) {
      throw InputError(msg + ": no space left on the device of '" + folder().string() + "' (" + mebibytes(free) +
                       " free); the published file is unchanged: free some space and rerun");
    }
    throw InputError(msg + "; the published file is unchanged (if this persists, the file is damaged: delete it to " +
                     "recompute its stages)");
  }

  /// Refuses work that cannot fit, before HDF5 runs out of space in the middle of it.
  void require_space(std::uintmax_t bytes, const std::string& what) const {
    const auto free = free_bytes(folder());
    if (free >= bytes && free - bytes >= kLowSpaceBytes) return;
    throw InputError("HDF5 store '" + path.string() + "': no space left to " + what + ": it needs about " +
                     mebibytes(bytes) + ", the device of '" + folder().string() + "' has " + mebibytes(free) +
                     " free; the published file is unchanged: free some space and rerun");
  }

  /// The file, opened on first use.
  H5::H5File& opened_file() {
    if (!is_open) open();
    return *file;
  }
  const H5::H5File& opened_file() const { return const_cast<Impl*>(this)->opened_file(); }
  [[nodiscard]] hid_t id() const { return opened_file().getId(); }

  /// The file for a change; a read-only or already published store refuses (a programming error).
  H5::H5File& writable_file() {
    if (mode == Mode::kRead) throw std::logic_error("store opened read-only: " + path.string());
    if (published) throw std::logic_error("store already published: " + path.string());
    return opened_file();
  }

  // After an H5Fclose that failed (a full disk) HDF5 1.10 can leave the file half torn down, and
  // a second H5Fclose, as H5File's destructor makes, crashes: such a handle is abandoned instead
  // (hdf5_exit.hpp).
  void close_file() {
    is_open = false;
    if (!file) return;
    std::unique_ptr<H5::H5File> closing = std::move(file);
    try {
      closing->close();
    } catch (...) {
      (void)closing.release();
      hdf5_file_abandoned() = true;
      throw;
    }
  }

  void open() {
    guard("open", "", [&] {
      if (mode == Mode::kRead) {
        file = std::make_unique<H5::H5File>(path.string(), H5F_ACC_RDONLY);
      } else {
        writing = true;
        // A leftover of a killed writer is garbage: one writer per output holds the lock.
        std::filesystem::remove(working_path());
        file = std::make_unique<H5::H5File>(working_path().string(), H5F_ACC_EXCL);
      }
    });
    is_open = true;
  }

  /// Publishes the working copy as the store file (atomic rename), only once HDF5 has written
  /// all of it: a failed flush or close leaves the published file as it was.
  void publish() {
    if (!writing || !is_open) return;
    guard("write", "", [&] {
      file->flush(H5F_SCOPE_GLOBAL);
      close_file();
    });
    is_open = false;
    guard("publish", working_path().string(), [&] { std::filesystem::rename(working_path(), path); });
    writing = false;
    published = true;
  }

  /// Drops the working copy without publishing it.
  void discard() noexcept {
    if (is_open) {
      try {
        close_file();
      } catch (...) {
      }
    }
    is_open = false;
    if (writing) {
      std::error_code ec;
      std::filesystem::remove(working_path(), ec);
    }
  }

  [[nodiscard]] static std::string resolve(const std::string& p) {
    const auto parts = split_path(p);
    if (parts.empty()) return "/";
    std::string out;
    for (const auto& s : parts) out += "/" + s;
    return out;
  }

  void ensure_group(const std::string& abs) {
    std::string cur;
    for (const auto& part : split_path(abs)) {
      cur += "/" + part;
      if (!link_exists(id(), cur)) opened_file().createGroup(cur);
    }
  }

  static std::string parent_of(const std::string& abs) {
    const auto pos = abs.find_last_of('/');
    return pos == 0 || pos == std::string::npos ? "/" : abs.substr(0, pos);
  }

  // A group or a dataset, whichever `abs` names (H5Object itself cannot be held by value).
  struct Object {
    H5::Group group;
    H5::DataSet dataset;
    bool is_dataset = false;
    H5::H5Object* operator->() { return is_dataset ? static_cast<H5::H5Object*>(&dataset) : &group; }
  };
  Object open_object(const std::string& abs) const {
    Object o;
    if (abs != "/" && opened_file().childObjType(abs) == H5O_TYPE_DATASET) {
      o.dataset = opened_file().openDataSet(abs);
      o.is_dataset = true;
    } else {
      o.group = opened_file().openGroup(abs);
    }
    return o;
  }

  /// Replaces attribute `name` of `p` with one of `type`, written by `put`.
  template <typename Put>
  void put_attribute(const std::string& p, const std::string& name, const H5::DataType& type, Put&& put) {
    std::lock_guard lock(hdf5_mutex());
    writable_file();
    const std::string abs = resolve(p);
    guard("write attribute " + name + " of", abs, [&] {
      auto obj = open_object(abs);
      if (obj->attrExists(name)) obj->removeAttr(name);
      put(obj->createAttribute(name, type, H5::DataSpace(H5S_SCALAR)));
    });
  }

  /// Reads attribute `name` of `p` (an InputError when it is missing).
  template <typename Get>
  decltype(auto) get_attribute(const std::string& p, const std::string& name, Get&& get) const {
    std::lock_guard lock(hdf5_mutex());
    const std::string abs = resolve(p);
    return guard("read attribute " + name + " of", abs, [&] {
      auto obj = open_object(abs);
      if (!obj->attrExists(name))
        throw InputError("HDF5 store '" + path.string() + "': '" + p + "' has no attribute " + name);
      return get(obj->openAttribute(name));
    });
  }

  void write_meta(H5::DataSet& ds, const DatasetMeta& meta) {
    auto put = [&](const char* n, const std::string& v) {
      H5::StrType t(H5::PredType::C_S1, std::max<std::size_t>(1, v.size()));
      auto a = ds.createAttribute(n, t, H5::DataSpace(H5S_SCALAR));
      a.write(t, v.empty() ? std::string(" ") : v);
    };
    put("units", meta.units);
    put("frame", meta.frame);
    put("convention", meta.convention);
  }

  static H5::DSetCreatPropList layout(const std::vector<hsize_t>& dims) {
    H5::DSetCreatPropList props;
    hsize_t total = 1;
    for (auto d : dims) total *= d;
    if (total >= 4096 && dims[0] > 0) {
      // Chunk along rows (~64k elements a chunk) and compress: keypoints and features are large.
      std::vector<hsize_t> chunk = dims;
      hsize_t row = total / dims[0];
      chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<hsize_t>(1, row)));
      props.setChunk(static_cast<int>(chunk.size()), chunk.data());
      props.setShuffle();
      props.setDeflate(1);
    }
    return props;
  }

  template <typename T>
  void write_array(const std::string& p, const T* data, const std::vector<hsize_t>& dims, const H5::PredType& type,
                   const DatasetMeta& meta) {
    std::lock_guard lock(hdf5_mutex());
    writable_file();
    const std::string abs = resolve(p);
    guard("write", abs, [&] {
      ensure_group(parent_of(abs));
      delete_link(id(), abs);
      H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
      H5::DataSet ds = opened_file().createDataSet(abs, type, space, layout(dims));
      if (space.getSimpleExtentNpoints() > 0) ds.write(data, type);
      write_meta(ds, meta);
    });
  }

  /// Opens dataset `p` and gives its shape; `read` then fills the caller's buffer.
  template <typename Read>
  decltype(auto) read_dataset(const std::string& p, Read&& read) const {
    std::lock_guard lock(hdf5_mutex());
    const std::string abs = resolve(p);
    return guard("read", abs, [&] {
      if (!link_exists(id(), abs)) {
        throw InputError("HDF5 store '" + path.string() + "' has no dataset '" + abs + "'");
      }
      H5::DataSet ds = opened_file().openDataSet(abs);
      H5::DataSpace space = ds.getSpace();
      std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
      space.getSimpleExtentDims(dims.data());
      return read(ds, dims);
    });
  }
};

H5Store::H5Store(const std::filesystem::path& path, Mode mode) : impl_(std::make_unique<Impl>()) {
  std::lock_guard lock(hdf5_mutex());
  H5::Exception::dontPrint();
  impl_->path = path;
  impl_->mode = mode;
  if (mode == Mode::kRead) {
    if (!std::filesystem::exists(path)) throw InputError("HDF5 store '" + path.string() + "' does not exist");
    impl_->open();
  } else {
    impl_->guard("create the folder of", path.string(), [&] {
      if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    });
    impl_->open();
    set_attribute("/", "software_version", std::string(kVersion));
    set_attribute("/", "software", std::string("debias"));
  }
}

H5Store::~H5Store() {
  if (!impl_) return;
  std::lock_guard lock(hdf5_mutex());
  // What was not committed is dropped: the file on disk keeps its last committed state.
  impl_->discard();
}
H5Store::H5Store(H5Store&&) noexcept = default;
H5Store& H5Store::operator=(H5Store&&) noexcept = default;

const std::filesystem::path& H5Store::path() const { return impl_->path; }

void H5Store::begin_group(const std::string& name, const std::string& stage, const std::string& job_hash) {
  std::lock_guard lock(hdf5_mutex());
  impl_->writable_file();
  const std::string g = "/" + name;
  impl_->guard("begin group", g, [&] {
    delete_link(impl_->id(), g);
    impl_->ensure_group(g);
  });
  set_attribute(g, "stage", stage);
  set_attribute(g, "job_hash", job_hash);
  set_attribute(g, "software_version", std::string(kVersion));
  set_attribute(g, "complete", std::int64_t{0});
}

void H5Store::commit_group(const std::string& name) {
  std::lock_guard lock(hdf5_mutex());
  if (!exists(name)) throw std::logic_error("commit_group without begin_group: " + name);
  set_attribute(name, "complete", std::int64_t{1});
  impl_->publish();
}

void H5Store::link_external(const std::string& p, const std::string& file, const std::string& object) {
  std::lock_guard lock(hdf5_mutex());
  impl_->writable_file();
  const std::string abs = Impl::resolve(p);
  impl_->guard("link", abs, [&] {
    impl_->ensure_group(Impl::parent_of(abs));
    delete_link(impl_->id(), abs);
    checked(H5Lcreate_external(file.c_str(), object.c_str(), impl_->id(), abs.c_str(), H5P_DEFAULT, H5P_DEFAULT),
            "H5Lcreate_external");
  });
}

std::string H5Store::external_target(const std::string& p) const {
  std::lock_guard lock(hdf5_mutex());
  const std::string abs = Impl::resolve(p);
  return impl_->guard("read link", abs, [&] {
    H5L_info_t info;
    if (!link_exists(impl_->id(), abs)) return std::string();
    checked(H5Lget_info(impl_->id(), abs.c_str(), &info, H5P_DEFAULT), "H5Lget_info");
    if (info.type != H5L_TYPE_EXTERNAL) return std::string();
    std::vector<char> buf(info.u.val_size);
    checked(H5Lget_val(impl_->id(), abs.c_str(), buf.data(), buf.size(), H5P_DEFAULT), "H5Lget_val");
    const char* file = nullptr;
    const char* object = nullptr;
    checked(H5Lunpack_elink_val(buf.data(), buf.size(), nullptr, &file, &object), "H5Lunpack_elink_val");
    return std::string(file) + ":" + object;
  });
}

bool H5Store::is_complete(const std::string& name, const std::string& job_hash) const {
  std::lock_guard lock(hdf5_mutex());
  // Looks at the published group itself, even while a newer partial one is being written.
  const std::string g = "/" + name;
  return impl_->guard("read group", g, [&] {
    if (!link_exists(impl_->id(), g)) return false;
    H5::Group group = impl_->opened_file().openGroup(g);
    if (!group.attrExists("complete")) return false;
    std::int64_t complete = 0;
    group.openAttribute("complete").read(H5::PredType::NATIVE_INT64, &complete);
    if (complete != 1) return false;
    if (job_hash.empty()) return true;
    if (!group.attrExists("job_hash")) return false;
    auto a = group.openAttribute("job_hash");
    std::string stored;
    a.read(a.getStrType(), stored);
    return stored == job_hash;
  });
}

void H5Store::remove(const std::string& p) {
  std::lock_guard lock(hdf5_mutex());
  impl_->writable_file();
  const std::string abs = Impl::resolve(p);
  impl_->guard("remove", abs, [&] { delete_link(impl_->id(), abs); });
}

void H5Store::copy_from(const H5Store& source, const std::string& source_path, const std::string& p) {
  std::lock_guard lock(hdf5_mutex());
  impl_->writable_file();
  const std::string from = Impl::resolve(source_path);
  const std::string abs = Impl::resolve(p);
  if (!source.exists(source_path))
    throw InputError("HDF5 store '" + source.path().string() + "' has no object '" + from + "'");
  // HDF5 1.10 can crash inside H5Ocopy when a write fails for lack of space, so a copy that may
  // not fit is refused before it starts; the source file's size bounds what the copy writes.
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(source.path(), ec);
  impl_->require_space(ec ? 0 : bytes, "copy '" + from + "' from '" + source.path().string() + "'");
  impl_->guard("copy '" + from + "' from '" + source.path().string() + "' to", abs, [&] {
    impl_->ensure_group(Impl::parent_of(abs));
    delete_link(impl_->id(), abs);
    checked(H5Ocopy(source.impl_->id(), from.c_str(), impl_->id(), abs.c_str(), H5P_DEFAULT, H5P_DEFAULT), "H5Ocopy");
  });
}

bool H5Store::exists(const std::string& p) const {
  std::lock_guard lock(hdf5_mutex());
  const std::string abs = Impl::resolve(p);
  return impl_->guard("read", abs, [&] { return link_exists(impl_->id(), abs); });
}

std::vector<std::string> H5Store::list(const std::string& group) const {
  std::lock_guard lock(hdf5_mutex());
  const std::string abs = Impl::resolve(group);
  return impl_->guard("list group", abs, [&] {
    std::vector<std::string> names;
    if (abs != "/" && !link_exists(impl_->id(), abs)) return names;
    H5::Group g = impl_->opened_file().openGroup(abs);
    const hsize_t n = g.getNumObjs();
    for (hsize_t i = 0; i < n; ++i) names.push_back(g.getObjnameByIdx(i));
    return names;
  });
}

void H5Store::write(const std::string& p, const RowMatrixXd& m, const DatasetMeta& meta) {
  impl_->write_array(p, m.data(), {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())},
                     H5::PredType::NATIVE_DOUBLE, meta);
}
void H5Store::write(const std::string& p, const RowMatrixXf& m, const DatasetMeta& meta) {
  impl_->write_array(p, m.data(), {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())},
                     H5::PredType::NATIVE_FLOAT, meta);
}
void H5Store::write(const std::string& p, const std::vector<double>& v, const DatasetMeta& meta) {
  impl_->write_array(p, v.data(), {static_cast<hsize_t>(v.size())}, H5::PredType::NATIVE_DOUBLE, meta);
}
void H5Store::write(const std::string& p, const std::vector<std::int64_t>& v, const DatasetMeta& meta) {
  impl_->write_array(p, v.data(), {static_cast<hsize_t>(v.size())}, H5::PredType::NATIVE_INT64, meta);
}
void H5Store::write(const std::string& p, const geometry::Trajectory& poses, const DatasetMeta& meta) {
  std::vector<double> flat;
  flat.reserve(poses.size() * 16);
  for (const auto& T : poses)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) flat.push_back(T(r, c));
  impl_->write_array(p, flat.data(), {static_cast<hsize_t>(poses.size()), 4, 4}, H5::PredType::NATIVE_DOUBLE, meta);
}

namespace {
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> read_2d(const H5::DataSet& ds,
                                                                               const std::vector<hsize_t>& dims,
                                                                               const H5::PredType& type) {
  const Eigen::Index rows = dims.empty() ? 0 : static_cast<Eigen::Index>(dims[0]);
  Eigen::Index cols = 1;
  for (std::size_t i = 1; i < dims.size(); ++i) cols *= static_cast<Eigen::Index>(dims[i]);
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(rows, cols);
  if (m.size() > 0) ds.read(m.data(), type);
  return m;
}
}  // namespace

RowMatrixXd H5Store::read_matrix(const std::string& p) const {
  return impl_->read_dataset(p, [](const H5::DataSet& ds, const std::vector<hsize_t>& dims) {
    return read_2d<double>(ds, dims, H5::PredType::NATIVE_DOUBLE);
  });
}

RowMatrixXf H5Store::read_matrix_f(const std::string& p) const {
  return impl_->read_dataset(p, [](const H5::DataSet& ds, const std::vector<hsize_t>& dims) {
    return read_2d<float>(ds, dims, H5::PredType::NATIVE_FLOAT);
  });
}

std::vector<double> H5Store::read_vector(const std::string& p) const {
  const RowMatrixXd m = read_matrix(p);
  return {m.data(), m.data() + m.size()};
}

std::vector<std::int64_t> H5Store::read_int64(const std::string& p) const {
  return impl_->read_dataset(p, [](const H5::DataSet& ds, const std::vector<hsize_t>& dims) {
    hsize_t n = 1;
    for (auto d : dims) n *= d;
    std::vector<std::int64_t> v(n);
    if (n > 0) ds.read(v.data(), H5::PredType::NATIVE_INT64);
    return v;
  });
}

geometry::Trajectory H5Store::read_poses(const std::string& p) const {
  return impl_->read_dataset(p, [&](const H5::DataSet& ds, const std::vector<hsize_t>& dims) {
    if (dims.size() != 3 || dims[1] != 4 || dims[2] != 4) {
      throw InputError("HDF5 store '" + impl_->path.string() + "': '" + p + "' is not an [N x 4 x 4] pose array");
    }
    std::vector<double> flat(dims[0] * 16);
    if (!flat.empty()) ds.read(flat.data(), H5::PredType::NATIVE_DOUBLE);
    geometry::Trajectory poses(dims[0]);
    for (std::size_t k = 0; k < poses.size(); ++k)
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) poses[k](r, c) = flat[16 * k + static_cast<std::size_t>(4 * r + c)];
    return poses;
  });
}

std::vector<std::size_t> H5Store::shape(const std::string& p) const {
  return impl_->read_dataset(p, [](const H5::DataSet&, const std::vector<hsize_t>& dims) {
    return std::vector<std::size_t>(dims.begin(), dims.end());
  });
}

H5Store::Storage H5Store::storage(const std::string& p) const {
  return impl_->read_dataset(p, [](const H5::DataSet& ds, const std::vector<hsize_t>&) {
    Storage out;
    const std::string bits = std::to_string(8 * ds.getDataType().getSize());
    switch (ds.getTypeClass()) {
      case H5T_FLOAT:
        out.dtype = "float" + bits;
        break;
      case H5T_INTEGER:
        out.dtype = (ds.getIntType().getSign() == H5T_SGN_NONE ? "uint" : "int") + bits;
        break;
      case H5T_STRING:
        out.dtype = "string";
        break;
      default:
        out.dtype = "other";
    }
    const H5::DSetCreatPropList props = ds.getCreatePlist();
    for (int i = 0; i < props.getNfilters(); ++i) {
      unsigned flags = 0, config = 0, values[8] = {};
      std::size_t n_values = 8;
      char name[64] = {};
      const H5Z_filter_t filter = props.getFilter(i, flags, n_values, values, sizeof name, name, config);
      const std::string text = filter == H5Z_FILTER_DEFLATE   ? "gzip " + std::to_string(n_values > 0 ? values[0] : 0)
                               : filter == H5Z_FILTER_SHUFFLE ? std::string("shuffle")
                                                              : std::string(name);
      out.filters += (out.filters.empty() ? "" : " + ") + text;
    }
    if (out.filters.empty()) out.filters = "none";
    return out;
  });
}

void H5Store::set_attribute(const std::string& p, const std::string& name, const std::string& value) {
  const H5::StrType t(H5::PredType::C_S1, std::max<std::size_t>(1, value.size()));
  impl_->put_attribute(p, name, t, [&](H5::Attribute a) { a.write(t, value.empty() ? std::string(" ") : value); });
}
void H5Store::set_attribute(const std::string& p, const std::string& name, double value) {
  impl_->put_attribute(p, name, H5::PredType::NATIVE_DOUBLE,
                       [&](H5::Attribute a) { a.write(H5::PredType::NATIVE_DOUBLE, &value); });
}
void H5Store::set_attribute(const std::string& p, const std::string& name, std::int64_t value) {
  impl_->put_attribute(p, name, H5::PredType::NATIVE_INT64,
                       [&](H5::Attribute a) { a.write(H5::PredType::NATIVE_INT64, &value); });
}

std::string H5Store::string_attribute(const std::string& p, const std::string& name) const {
  return impl_->get_attribute(p, name, [](H5::Attribute a) {
    std::string v;
    a.read(a.getStrType(), v);
    return v == " " ? std::string() : v;
  });
}
double H5Store::double_attribute(const std::string& p, const std::string& name) const {
  return impl_->get_attribute(p, name, [](H5::Attribute a) {
    double v = 0;
    a.read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  });
}
std::int64_t H5Store::int_attribute(const std::string& p, const std::string& name) const {
  return impl_->get_attribute(p, name, [](H5::Attribute a) {
    std::int64_t v = 0;
    a.read(H5::PredType::NATIVE_INT64, &v);
    return v;
  });
}
bool H5Store::has_attribute(const std::string& p, const std::string& name) const {
  std::lock_guard lock(hdf5_mutex());
  const std::string abs = Impl::resolve(p);
  return impl_->guard("read attribute " + name + " of", abs, [&] {
    if (abs != "/" && !link_exists(impl_->id(), abs)) return false;
    return impl_->open_object(abs)->attrExists(name);
  });
}

namespace {
std::string attribute_as_text(H5::Attribute& a) {
  switch (a.getTypeClass()) {
    case H5T_INTEGER: {
      std::int64_t v = 0;
      a.read(H5::PredType::NATIVE_INT64, &v);
      return std::to_string(v);
    }
    case H5T_FLOAT: {
      double v = 0;
      a.read(H5::PredType::NATIVE_DOUBLE, &v);
      std::ostringstream os;
      os.precision(10);
      os << v;
      return os.str();
    }
    case H5T_STRING: {
      std::string v;
      a.read(a.getStrType(), v);
      return v;
    }
    default:
      return "(unsupported type)";
  }
}
}  // namespace

std::string H5Store::attribute_text(const std::string& p, const std::string& name) const {
  if (!has_attribute(p, name)) return "";
  return impl_->get_attribute(p, name, [](H5::Attribute a) { return attribute_as_text(a); });
}

std::vector<std::string> H5Store::attribute_names(const std::string& p) const {
  std::lock_guard lock(hdf5_mutex());
  const std::string abs = Impl::resolve(p);
  return impl_->guard("list the attributes of", abs, [&] {
    auto obj = impl_->open_object(abs);
    std::vector<std::string> names;
    const int n = obj->getNumAttrs();
    for (int i = 0; i < n; ++i) names.push_back(obj->openAttribute(static_cast<unsigned>(i)).getName());
    return names;
  });
}

void H5Store::flush() {
  std::lock_guard lock(hdf5_mutex());
  if (impl_->is_open) impl_->guard("write", "", [&] { impl_->file->flush(H5F_SCOPE_GLOBAL); });
}

void H5Store::commit_file() {
  std::lock_guard lock(hdf5_mutex());
  impl_->publish();
}

namespace {

std::string member_path(const std::string& group, const std::string& name) {
  return group == "/" ? "/" + name : group + "/" + name;
}

// The shape of a dataset; nullopt for a group (a damaged dataset then fails as a group).
std::optional<std::vector<std::size_t>> dataset_shape(const H5Store& s, const std::string& p) {
  try {
    return s.shape(p);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? " x " : "") + std::to_string(shape[i]);
  return out + "]";
}

void describe_all(const H5Store& s, const std::string& group, int depth, std::ostringstream& out) {
  const std::string indent(static_cast<std::size_t>(2 * depth), ' ');
  auto attrs = [&](const std::string& p) {
    for (const auto& a : s.attribute_names(p)) {
      out << indent << "  @" << a << " = " << s.attribute_text(p, a) << "\n";
    }
  };
  if (depth == 0) attrs(group);
  for (const auto& name : s.list(group)) {
    const std::string p = member_path(group, name);
    if (const auto shape = dataset_shape(s, p)) {
      out << indent << name << "  " << shape_text(*shape) << "\n";
      attrs(p);
    } else {
      const std::string target = s.external_target(p);
      out << indent << name << "/" << (target.empty() ? "" : "  -> " + target) << "\n";
      attrs(p);
      describe_all(s, p, depth + 1, out);
    }
  }
}

// Element type, filters and units of a dataset: "float64, shuffle + gzip 1, units m".
std::string storage_text(const H5Store& s, const std::string& p) {
  const H5Store::Storage st = s.storage(p);
  const std::string units = s.has_attribute(p, "units") ? s.attribute_text(p, "units") : "";
  return st.dtype + ", " + st.filters + (units.empty() ? "" : ", units " + units);
}

// Groups with more datasets than this, all datasets, are listed as one line.
constexpr std::size_t kManyDatasets = 12;

// "1204 datasets 000000 .. 001203, [812..2410 x 8], float32, shuffle + gzip 1, units m" when
// every member of `group` is a dataset and there are many; empty otherwise.
std::string many_datasets_line(const H5Store& s, const std::string& group, const std::vector<std::string>& names) {
  if (names.size() <= kManyDatasets) return "";
  std::vector<std::size_t> lo, hi;
  std::vector<std::string> kinds;
  for (const auto& name : names) {
    const std::string p = member_path(group, name);
    const auto shape = dataset_shape(s, p);
    if (!shape) return "";
    if (lo.empty()) lo = hi = *shape;
    if (shape->size() != lo.size()) return "";
    for (std::size_t d = 0; d < lo.size(); ++d)
      lo[d] = std::min(lo[d], (*shape)[d]), hi[d] = std::max(hi[d], (*shape)[d]);
    std::string kind = storage_text(s, p);
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(std::move(kind));
  }
  std::string shapes = "[";
  for (std::size_t d = 0; d < lo.size(); ++d)
    shapes += (d ? " x " : "") + std::to_string(lo[d]) + (hi[d] == lo[d] ? "" : ".." + std::to_string(hi[d]));
  std::string line =
      std::to_string(names.size()) + " datasets " + names.front() + " .. " + names.back() + ", " + shapes + "]";
  for (std::size_t k = 0; k < kinds.size(); ++k) line += (k == 0 ? ", " : " | ") + kinds[k];
  return line;
}

void describe_summary(const H5Store& s, const std::string& group, int depth, std::ostringstream& out) {
  const std::string indent(static_cast<std::size_t>(2 * depth), ' ');
  for (const auto& name : s.list(group)) {
    const std::string p = member_path(group, name);
    if (const auto shape = dataset_shape(s, p)) {
      out << indent << name << "  " << shape_text(*shape) << "  " << storage_text(s, p) << "\n";
      continue;
    }
    const std::string target = s.external_target(p);
    const std::vector<std::string> members = s.list(p);
    const std::string many = many_datasets_line(s, p, members);
    out << indent << name << "/" << (target.empty() ? "" : "  -> " + target) << (many.empty() ? "" : "  " + many)
        << "\n";
    if (many.empty()) describe_summary(s, p, depth + 1, out);
  }
}

}  // namespace

std::string describe_store(const std::filesystem::path& path, const DescribeOptions& options) {
  H5Store s(path, H5Store::Mode::kRead);
  const std::string group = options.group.empty() ? "/" : options.group;
  if (group != "/" && (!s.exists(group) || dataset_shape(s, group))) {
    throw InputError("HDF5 store '" + path.string() + "' has no group '" + group + "'");
  }
  std::ostringstream out;
  out << path.string() << (group == "/" ? "" : ":" + group) << "\n";
  if (options.all) {
    describe_all(s, group, 0, out);
  } else {
    describe_summary(s, group, 0, out);
  }
  return out.str();
}

}  // namespace debias::io
