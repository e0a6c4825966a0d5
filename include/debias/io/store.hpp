#pragma once
// An HDF5 file of the store (layout in schemas/store.md: one file per sequence and stage, plus
// run-level files). Every dataset carries `units`, `frame`, `convention` attributes; every
// committed group carries the stage that wrote it, its keys and the software version.
//
// Crash safety: a file is written whole, never edited. A writer (Mode::kWrite) fills a new file
// under a temporary name ("<file>.writing") and publishes it with one rename at commit_group()
// or commit_file(), so a process killed at any moment leaves the last published file intact and
// a reader never sees half a file. What was not committed is dropped.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::io {

/// What a dataset means: physical units, the frame it is expressed in, the convention used.
struct DatasetMeta {
  std::string units = "1";
  std::string frame = "none";
  std::string convention = "";
};

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class H5Store {
 public:
  /// kRead opens a published file read-only; kWrite starts a new file that replaces `path` (if
  /// any) only when committed. A file that HDF5 cannot open is an InputError naming it.
  enum class Mode { kRead, kWrite };
  H5Store(const std::filesystem::path& path, Mode mode);
  ~H5Store();
  H5Store(H5Store&&) noexcept;
  H5Store& operator=(H5Store&&) noexcept;
  H5Store(const H5Store&) = delete;
  H5Store& operator=(const H5Store&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const;

  /// Starts group `name`, stamped with the stage, the job hash and complete = 0.
  void begin_group(const std::string& name, const std::string& stage, const std::string& job_hash);
  /// Marks group `name` complete and publishes the file (commit_file); the store is closed then.
  void commit_group(const std::string& name);
  /// True when `name` exists, is marked complete and (if job_hash is not empty) was written
  /// for that job hash.
  [[nodiscard]] bool is_complete(const std::string& name, const std::string& job_hash = "") const;
  /// Makes `path` an external link to `object` in the HDF5 file `file` (relative to this file's
  /// folder), so one file can be the entry point to several.
  void link_external(const std::string& path, const std::string& file, const std::string& object);
  /// "file:object" when `path` is an external link, else empty.
  [[nodiscard]] std::string external_target(const std::string& path) const;
  void remove(const std::string& path);
  [[nodiscard]] bool exists(const std::string& path) const;
  /// Names of the members of a group ("/" for the root).
  [[nodiscard]] std::vector<std::string> list(const std::string& group) const;

  /// Writes a dataset. `path` is "group/.../name"; intermediate groups are created.
  /// Matrices are stored row-major [rows x cols]; large ones chunked and compressed.
  void write(const std::string& path, const RowMatrixXd& m, const DatasetMeta& meta);
  void write(const std::string& path, const RowMatrixXf& m, const DatasetMeta& meta);
  void write(const std::string& path, const std::vector<double>& v, const DatasetMeta& meta);
  void write(const std::string& path, const std::vector<std::int64_t>& v, const DatasetMeta& meta);
  /// Poses as [N x 4 x 4] doubles.
  void write(const std::string& path, const geometry::Trajectory& poses, const DatasetMeta& meta);
  /// Copies a dataset or group, with its attributes, from another store to `path` (replacing what
  /// is there). The compressed chunks are copied as they are: no decompression, no recompression.
  void copy_from(const H5Store& source, const std::string& source_path, const std::string& path);

  [[nodiscard]] RowMatrixXd read_matrix(const std::string& path) const;
  [[nodiscard]] RowMatrixXf read_matrix_f(const std::string& path) const;
  [[nodiscard]] std::vector<double> read_vector(const std::string& path) const;
  [[nodiscard]] std::vector<std::int64_t> read_int64(const std::string& path) const;
  [[nodiscard]] geometry::Trajectory read_poses(const std::string& path) const;
  /// Shape of a dataset.
  [[nodiscard]] std::vector<std::size_t> shape(const std::string& path) const;
  /// How a dataset is stored, for listings: its element type ("float64", "int64", "string")
  /// and its filters ("shuffle + gzip 1", "none").
  struct Storage {
    std::string dtype, filters;
  };
  [[nodiscard]] Storage storage(const std::string& path) const;

  /// Attributes on a group or dataset ("/" for the file).
  void set_attribute(const std::string& path, const std::string& name, const std::string& value);
  void set_attribute(const std::string& path, const std::string& name, double value);
  void set_attribute(const std::string& path, const std::string& name, std::int64_t value);
  [[nodiscard]] std::string string_attribute(const std::string& path, const std::string& name) const;
  [[nodiscard]] double double_attribute(const std::string& path, const std::string& name) const;
  [[nodiscard]] std::int64_t int_attribute(const std::string& path, const std::string& name) const;
  [[nodiscard]] bool has_attribute(const std::string& path, const std::string& name) const;
  [[nodiscard]] std::vector<std::string> attribute_names(const std::string& path) const;
  /// Any attribute as text (integers, floats, strings), for listings.
  [[nodiscard]] std::string attribute_text(const std::string& path, const std::string& name) const;

  /// Flushes HDF5's buffers of the file being written.
  void flush();
  /// Publishes the file being written: flush, close, rename over `path`. Later writes throw.
  void commit_file();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What `debias inspect` prints of a store.
struct DescribeOptions {
  /// Every group, dataset and attribute; otherwise a summary: groups, and datasets with shape,
  /// type, filters and units, a group of many datasets alike (the keypoints of every frame) in one line.
  bool all = false;
  std::string group = "/";  ///< only this group (with `all`: listed whole)
};
/// Human-readable listing of a store, as `debias inspect` prints it.
std::string describe_store(const std::filesystem::path& path, const DescribeOptions& options = {});

}  // namespace debias::io
