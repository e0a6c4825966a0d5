#pragma once
// Where each stage's output lives in the store, and the keys that tell whether it is current.
//
// Every stage writes its own files: <output>/store/<seq>/<stage>.h5 per sequence, and
// <output>/store/<stage>.h5 (cv, report, diagnose) or <output>/model.h5 per run. A file's group
// is stamped with
//   job_hash  the stage's settings hash (Job::hash),
//   sources   what the stage read: the data files' identity (extract) or the identity of each
//             upstream stage file,
//   key       digest of job_hash and sources: the stage is skipped when its file carries the key
//             computed now,
//   identity  key and a stamp unique to the write: what later stages put in their sources, so a
//             stage recomputed (even with --force) changes the keys of every stage after it.
// store/<seq>.h5 is the entry point to a sequence: one external link per stage file.
#include <string>
#include <utility>
#include <vector>

#include "debias/io/store.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

/// The store layout this build writes; store/<seq>.h5 carries it as attribute layout_version.
inline constexpr std::int64_t kLayoutVersion = 2;

/// <output>/store/<seq>/<group>.h5.
fs::path stage_file(const Job& job, const std::string& seq, const std::string& group);

/// What a stage read, as (name, identity) pairs in the order read.
class Inputs {
 public:
  void add(const std::string& name, const std::string& identity) { items_.emplace_back(name, identity); }
  /// Adds the identity of `group` in `file` (read_identity).
  void add_file(const std::string& name, const fs::path& file, const std::string& group, const std::string& hint);
  [[nodiscard]] std::string text() const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;
};

/// The key of a stage's output: digest of its settings hash and its inputs.
std::string stage_key(const std::string& settings_hash, const Inputs& inputs);

/// The `identity` of the complete group `group` ("" = the root) of `file`; InputError naming the
/// file and `hint` (what to run) when it is missing or incomplete.
std::string read_identity(const fs::path& file, const std::string& group, const std::string& hint);

/// read_identity, or "none" when the file or its complete group is missing (an optional input).
std::string identity_or_none(const fs::path& file, const std::string& group);

/// True when `file` holds `group` complete under `key`.
bool is_current(const fs::path& file, const std::string& group, const std::string& key);

/// Stamps object `obj` of a store being written with job_hash, sources, key and a new identity.
void stamp(io::H5Store& store, const std::string& obj, const std::string& settings_hash, const Inputs& inputs);

/// A new file for `group` (written under a temporary name), the group begun and stamped.
io::H5Store begin_stage_file(const fs::path& file, const std::string& group, const std::string& stage,
                             const std::string& settings_hash, const Inputs& inputs);

/// Commits the stage file of sequence `seq` and rewrites the sequence's entry point.
void publish_stage_file(io::H5Store& store, const std::string& group, const Job& job, const std::string& seq);

/// Rewrites store/<seq>.h5: layout_version and one external link per stage file of `seq`.
void write_sequence_index(const Job& job, const std::string& seq);

/// InputError when a store/<seq>.h5 of these sequences is of another layout than this build's.
void check_store_layout(const Job& job, const std::vector<std::string>& sequences);

}  // namespace debias::pipeline
