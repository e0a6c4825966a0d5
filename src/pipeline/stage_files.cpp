#include "stage_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>

#include "debias/base/error.hpp"
#include "digest.hpp"

namespace debias::pipeline {
namespace {

// Unique to one write: the clock, the process and a counter.
std::string write_stamp() {
  static std::atomic<std::uint64_t> counter{0};
  const auto now = std::chrono::system_clock::now().time_since_epoch().count();
  return std::to_string(now) + "/" + std::to_string(::getpid()) + "/" + std::to_string(counter++);
}

std::string object(const std::string& group) { return group.empty() ? "/" : group; }

bool complete(const io::H5Store& s, const std::string& obj) {
  return s.exists(obj) && s.has_attribute(obj, "complete") && s.int_attribute(obj, "complete") == 1;
}

}  // namespace

fs::path stage_file(const Job& job, const std::string& seq, const std::string& group) {
  return job.store_dir() / seq / (group + ".h5");
}

void Inputs::add_file(const std::string& name, const fs::path& file, const std::string& group,
                      const std::string& hint) {
  add(name, read_identity(file, group, hint));
}

std::string Inputs::text() const {
  std::string out;
  for (const auto& [name, identity] : items_) out += (out.empty() ? "" : "; ") + name + "=" + identity;
  return out;
}

std::string stage_key(const std::string& settings_hash, const Inputs& inputs) {
  return digest(settings_hash + "|" + inputs.text());
}

std::string read_identity(const fs::path& file, const std::string& group, const std::string& hint) {
  if (!fs::exists(file)) throw InputError(file.string() + " does not exist; " + hint);
  const io::H5Store s(file, io::H5Store::Mode::kRead);
  const std::string obj = object(group);
  if (!complete(s, obj) || !s.has_attribute(obj, "identity"))
    throw InputError(file.string() + " has no complete " + (group.empty() ? "file" : group) + "; " + hint);
  return s.string_attribute(obj, "identity");
}

std::string identity_or_none(const fs::path& file, const std::string& group) {
  if (!fs::exists(file)) return "none";
  const io::H5Store s(file, io::H5Store::Mode::kRead);
  const std::string obj = object(group);
  return complete(s, obj) && s.has_attribute(obj, "identity") ? s.string_attribute(obj, "identity") : "none";
}

bool is_current(const fs::path& file, const std::string& group, const std::string& key) {
  if (!fs::exists(file)) return false;
  const io::H5Store s(file, io::H5Store::Mode::kRead);
  const std::string obj = object(group);
  return complete(s, obj) && s.has_attribute(obj, "key") && s.string_attribute(obj, "key") == key;
}

io::H5Store begin_stage_file(const fs::path& file, const std::string& group, const std::string& stage,
                             const std::string& settings_hash, const Inputs& inputs) {
  io::H5Store s(file, io::H5Store::Mode::kWrite);
  s.begin_group(group, stage, settings_hash);
  stamp(s, group, settings_hash, inputs);
  return s;
}

void stamp(io::H5Store& store, const std::string& obj, const std::string& settings_hash, const Inputs& inputs) {
  const std::string key = stage_key(settings_hash, inputs);
  store.set_attribute(obj, "job_hash", settings_hash);
  store.set_attribute(obj, "sources", inputs.text());
  store.set_attribute(obj, "key", key);
  store.set_attribute(obj, "identity", digest(key + "|" + write_stamp()));
}

void publish_stage_file(io::H5Store& store, const std::string& group, const Job& job, const std::string& seq) {
  store.commit_group(group);
  write_sequence_index(job, seq);
}

void write_sequence_index(const Job& job, const std::string& seq) {
  const fs::path dir = job.store_dir() / seq;
  io::H5Store index(job.store_path(seq), io::H5Store::Mode::kWrite);
  index.set_attribute("/", "layout_version", kLayoutVersion);
  index.set_attribute("/", "layout", std::string("external links to " + seq + "/<stage>.h5 (schemas/store.md)"));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".h5") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string group = f.stem().string();
    index.link_external(group, seq + "/" + f.filename().string(), "/" + group);
  }
  index.commit_file();
}

void check_store_layout(const Job& job, const std::vector<std::string>& sequences) {
  for (const auto& seq : sequences) {
    const fs::path index = job.store_path(seq);
    if (!fs::exists(index)) {
      // The entry point is derived: one deleted (or never written) is written again.
      if (fs::is_directory(job.store_dir() / seq)) write_sequence_index(job, seq);
      continue;
    }
    const io::H5Store s(index, io::H5Store::Mode::kRead);
    const std::int64_t version = s.has_attribute("/", "layout_version") ? s.int_attribute("/", "layout_version") : 1;
    if (version == kLayoutVersion) continue;
    throw InputError("store '" + index.string() + "' has layout version " + std::to_string(version) +
                     (version == 1 ? " (one file per sequence, a group per stage)" : "") +
                     "; this debias reads and writes layout version " + std::to_string(kLayoutVersion) +
                     " (store/<seq>/<stage>.h5, schemas/store.md): delete '" + job.store_dir().string() +
                     "' (or move it away to keep it) and rerun");
  }
}

}  // namespace debias::pipeline
