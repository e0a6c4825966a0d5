#include "debias/pipeline/job.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "debias/version.hpp"
#include "digest.hpp"
#include "job_tables.hpp"
#include "yaml_reader.hpp"

namespace debias::pipeline {
namespace {

// "jobs/x.yaml (with --set a=1, --set b=2)": settings checked after reading may come from either.
std::string with_overrides(const std::string& file, const std::vector<std::string>& overrides) {
  std::string out = file;
  for (std::size_t i = 0; i < overrides.size(); ++i) out += (i == 0 ? " (with --set " : ", --set ") + overrides[i];
  return overrides.empty() ? out : out + ")";
}

// "sequences[2]" -> ("sequences", 2).
std::pair<std::string, std::optional<std::size_t>> split_index(const std::string& part, const std::string& text) {
  const auto open = part.find('[');
  if (open == std::string::npos) return {part, std::nullopt};
  if (part.back() != ']' || open == 0)
    throw InputError("--set '" + text + "': expected name[index], got '" + part + "'");
  const std::string digits = part.substr(open + 1, part.size() - open - 2);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
    throw InputError("--set '" + text + "': expected name[index], got '" + part + "'");
  return {part.substr(0, open), std::stoul(digits)};
}

/// Applies `--set key.path=value` (a list element as name[index]) and returns the key path.
std::string apply_override(YAML::Node& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set '" + text + "': expected key.path=value");
  const std::string key = text.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError("--set '" + text + "': value is not valid YAML: " + e.what());
  }
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  // yaml-cpp nodes are handles: walking with operator[] on copies edits the same tree.
  YAML::Node at = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    auto [name, index] = split_index(parts[i], text);
    const bool last = i + 1 == parts.size() && !index;
    if (last) {
      at[name] = value;
      break;
    }
    YAML::Node next = at[name];
    if (index) {
      if (!next.IsSequence() || *index >= next.size())
        throw InputError("--set '" + text + "': '" + name + "' has no element " + std::to_string(*index));
      if (i + 1 == parts.size()) {
        next[*index] = value;
        break;
      }
      next.reset(next[*index]);
    } else if (!next || next.IsNull()) {
      at[name] = YAML::Node(YAML::NodeType::Map);
      next.reset(at[name]);
    }
    if (!next.IsMap()) throw InputError("--set '" + text + "': '" + parts[i] + "' is not a mapping");
    at.reset(next);  // rebinds the handle (operator= would overwrite the node)
  }
  return key;
}

// Stage graph: each stage after those it reads. Run-level stages over sequences read the
// per-sequence hashes of `over` (training: with ground truth; test: without). A stage's revision
// is raised with every change of its code that changes its output at the same settings.
const std::vector<StageInfo>& stage_defs() {
  static const std::vector<StageInfo> defs = {
      {"extract", true, {}, ""},
      {"odometry", true, {"extract"}, ""},
      {"errors", true, {"odometry"}, ""},
      {"map", true, {"odometry"}, ""},
      {"cv_fit", false, {"errors"}, "training"},
      {"cv", false, {"cv_fit"}, ""},
      // Reads the training drives' odometry and ground truth (which the errors stage stands for).
      {"calibrate", false, {"errors"}, "training"},
      // Revision 1: session 18's constant learned only on drives climbing alike, at the same settings.
      {"correct", false, {"cv", "calibrate"}, "", 1},
      {"train", false, {"cv"}, ""},
      {"apply", false, {"train", "odometry"}, "test"},
      // Revision 1: session 20's warning for a drive whose odometry is likely lost.
      {"report", false, {"correct", "apply"}, "", 1},
      {"diagnose", false, {"cv"}, ""},
  };
  return defs;
}

const StageInfo& stage_def(const std::string& stage) {
  for (const auto& d : stage_defs())
    if (d.name == stage) return d;
  throw std::logic_error("no stage '" + stage + "' in the hash graph");
}

// "dataset.sim.sequences[3].path.length" -> "dataset.sim.sequences[].path.length": a sequence's
// settings do not depend on its place in the list.
std::string without_index(const std::string& path) {
  std::string out;
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += path[i];
    if (path[i] == '[') {
      while (i + 1 < path.size() && path[i + 1] != ']') ++i;
    }
  }
  return out;
}

// A stage's code revision, as its key's text says it ("" before the first).
std::string revision_line(const StageInfo& d) {
  return d.revision > 0 ? "revision=" + std::to_string(d.revision) + "\n" : std::string();
}

/// Every resolved setting of `stage` that applies to `sequence` ("" = the run's), one a line.
std::string stage_settings(const Job& job, const std::string& stage, const std::string& sequence) {
  std::string out;
  job_table().visit(job, {}, [&](const fields::Leaf& l) {
    if (l.stage == stage && (l.sequence.empty() || l.sequence == sequence))
      out += without_index(l.path) + "=" + l.value.dump() + "\n";
  });
  return out;
}

}  // namespace

const std::vector<StageInfo>& stage_graph() { return stage_defs(); }
const StageInfo& stage_info(const std::string& stage) { return stage_def(stage); }

std::vector<std::string> training_sequences(const Job& job) {
  if (job.dataset.kind == DatasetSpec::Kind::kKitti) return job.dataset.sequences;
  std::vector<std::string> out;
  for (const auto& s : job.dataset.sim_sequences)
    if (s.ground_truth) out.push_back(s.name);
  for (const auto& s : job.dataset.folder_sequences)
    if (s.poses) out.push_back(s.name);
  for (const auto& s : job.dataset.bag_sequences)
    if (s.has_ground_truth()) out.push_back(s.name);
  return out;
}

std::vector<std::string> test_sequences(const Job& job) {
  if (job.dataset.kind == DatasetSpec::Kind::kKitti) return job.dataset.test_sequences;
  std::vector<std::string> out;
  for (const auto& s : job.dataset.sim_sequences)
    if (!s.ground_truth) out.push_back(s.name);
  for (const auto& s : job.dataset.folder_sequences)
    if (!s.poses) out.push_back(s.name);
  for (const auto& s : job.dataset.bag_sequences)
    if (!s.has_ground_truth()) out.push_back(s.name);
  return out;
}

std::string Job::hash(const std::string& stage, const std::string& sequence) const {
  const StageInfo& d = stage_def(stage);
  if (!d.per_sequence) throw std::logic_error("stage '" + stage + "' is not per sequence");
  std::string text = std::string(kVersion) + "|" + stage + "|sequence=" + sequence + "\n";
  text += revision_line(d) + stage_settings(*this, stage, sequence);
  for (const auto& in : d.inputs) text += in + "=" + hash(in, sequence) + "\n";
  return digest(text);
}

std::string Job::hash(const std::string& stage) const {
  const StageInfo& d = stage_def(stage);
  if (d.per_sequence) throw std::logic_error("stage '" + stage + "' is per sequence: name the sequence");
  std::string text = std::string(kVersion) + "|" + stage + "\n" + revision_line(d) + stage_settings(*this, stage, "");
  const auto over = d.over == "training" ? training_sequences(*this)
                    : d.over == "test"   ? test_sequences(*this)
                                         : std::vector<std::string>{};
  for (const auto& in : d.inputs) {
    if (!stage_def(in).per_sequence) {
      text += in + "=" + hash(in) + "\n";
      continue;
    }
    for (const auto& seq : over) text += in + "(" + seq + ")=" + hash(in, seq) + "\n";
  }
  return digest(text);
}

namespace {
Job read_job(const fs::path& path, const std::vector<std::string>& overrides);
}  // namespace

Job load_job(const fs::path& path, const std::vector<std::string>& overrides) {
  try {
    return read_job(path, overrides);
  } catch (const YAML::Exception& e) {
    // A conversion the strict reader did not foresee (yaml-cpp throws from as<>): still bad
    // input, named by file and line.
    const std::string line = e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1);
    throw InputError(with_overrides(path.string(), overrides) + line + ": " + e.msg);
  }
}

namespace {

YAML::Node load_yaml(const fs::path& path) {
  const std::string file = path.string();
  if (!fs::exists(path)) throw InputError("job file '" + file + "' does not exist");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw InputError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file + ": a job file must be a YAML mapping");
  return root;
}

// The invariants that tie several fields together live with the structs.
void validate_structs(const Job& job, const std::string& where) {
  try {
    cloud::validate(job.extract.config);
    job.odometry.validate();
    job.cv.gp.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(where + ": " + e.what());
  } catch (const std::runtime_error& e) {  // InputError
    throw InputError(where + ": " + e.what());
  }
}

Job read_job(const fs::path& path, const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml(path);
  const std::string file = path.string();
  auto applied = std::make_shared<Overrides>();
  for (const auto& o : overrides) applied->emplace_back(apply_override(root, o), o);

  Job job;
  job.source = path;
  YamlReader top(root, "", file, applied);
  if (!top.has("dataset")) throw InputError(file + ": 'dataset' is required");
  job_table().read(top, job);
  if (job.name.empty()) job.name = path.stem().string();
  if (job.output.empty()) job.output = fs::path("results") / job.name;
  validate_structs(job, with_overrides(file, overrides));
  return job;
}

// "[0.01, 100]", "(0, 1]", "a | b", from a leaf's schema.
std::string range_text(const fields::json& s) {
  if (s.contains("enum")) {
    std::string out;
    for (const auto& v : s["enum"]) out += (out.empty() ? "" : " | ") + v.get<std::string>();
    return out;
  }
  if (s.contains("oneOf")) {
    std::string out;
    for (const auto& alt : s["oneOf"]) out += (out.empty() ? "" : " or ") + range_text(alt);
    return out;
  }
  if (s.contains("const")) return s["const"].dump();
  const std::string type = s.value("type", "");
  if (type == "array") return "list of " + (s.contains("items") ? range_text(s["items"]) : std::string("values"));
  if (type != "number" && type != "integer") return type;
  const bool excl = s.contains("exclusiveMinimum");
  const std::string lo = excl ? s["exclusiveMinimum"].dump() : (s.contains("minimum") ? s["minimum"].dump() : "-inf");
  const std::string hi = s.contains("maximum") ? s["maximum"].dump() : "inf";
  return (type == "integer" ? "integer " : "") + std::string(excl ? "(" : "[") + lo + ", " + hi + "]";
}

}  // namespace

std::vector<Setting> job_settings(const Job& job) {
  std::vector<Setting> out;
  job_table().visit(job, {}, [&](const fields::Leaf& l) {
    out.push_back(
        {l.path, l.value.dump(), l.fallback.dump(), l.schema.dump(), range_text(l.schema), l.doc, l.stage, l.sequence});
  });
  return out;
}

std::string job_schema() {
  fields::json s = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"$id", "https://debias.example/schemas/job.schema.json"},
      {"title", "debias job"},
  };
  const auto body = job_table().schema(
      "A debias batch job: the dataset, each stage's parameters, where results go. Relative paths "
      "are relative to the directory debias is run from. Generated by `debias schema` from the "
      "field tables that also drive the C++ loader (src/pipeline/job_tables.cpp).");
  for (const auto& [k, v] : body.items()) s[k] = v;
  return s.dump(2) + "\n";
}

}  // namespace debias::pipeline
