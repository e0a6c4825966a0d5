#pragma once
// The HDF5 store: one file per sequence (<out>/store/<seq>.h5) plus run-level files.
// Layout in schemas/store.md. Every dataset carries `units`, `frame`, `convention`
// attributes; every committed group carries the stage that wrote it, the job hash and the
// software version.
//
// Crash safety, two layers:
// - A writer never modifies the file in place: it works on a private copy ("<file>.writing")
//   that atomically replaces the file at commit_group() (or commit_file()). A process killed at
//   any moment leaves the last committed file intact; what was not committed is dropped.
// - Inside the file a stage writes "<group>.partial" and commit_group() renames it to "<group>"
//   and stamps complete = 1, so a reader never takes unfinished work for a result.
// Resumable work (extraction) keeps its progress in separate small files (see the extract stage).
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
  enum class Mode { kRead, kReadWrite };

  /// Opens (kReadWrite: creates when missing) an HDF5 file. A file that HDF5 cannot open is
  /// reported as an InputError naming it. kReadWrite reads the published file until the first
  /// write, which makes the private working copy (so a stage that finds its group complete and
  /// returns copies nothing).
  H5Store(const std::filesystem::path& path, Mode mode);
  ~H5Store();
  H5Store(H5Store&&) noexcept;
  H5Store& operator=(H5Store&&) noexcept;
  H5Store(const H5Store&) = delete;
  H5Store& operator=(const H5Store&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const;

  /// Starts writing group `name` as "<name>.partial" (a stale partial group is discarded).
  void begin_group(const std::string& name, const std::string& stage, const std::string& job_hash);
  /// Publishes "<name>.partial" as "<name>" (replacing an older complete group) and marks it complete.
  void commit_group(const std::string& name);
  /// True when `name` exists, is marked complete and (if job_hash is not empty) was written
  /// for that job hash.
  [[nodiscard]] bool is_complete(const std::string& name, const std::string& job_hash = "") const;
  void remove(const std::string& path);
  [[nodiscard]] bool exists(const std::string& path) const;
  /// Names of the members of a group ("/" for the root).
  [[nodiscard]] std::vector<std::string> list(const std::string& group) const;

  /// Writes a dataset. `path` is "group/.../name"; when its first component is a group begun
  /// with begin_group, the write goes to the partial group. Intermediate groups are created.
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

  /// Flushes HDF5's buffers of the working copy.
  void flush();
  /// Publishes the working copy without committing a group (attributes-only updates).
  void commit_file();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Human-readable listing of a store (groups, datasets with shape/dtype, attributes), as
/// `debias inspect` prints it.
std::string describe_store(const std::filesystem::path& path);

}  // namespace debias::io
