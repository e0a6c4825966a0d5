// The field tables behind the job loader: every setting enters the hash of its own stage and the
// stages after it and no other, per-sequence hashes see only their sequence, and the committed
// schema is the generated one.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/pipeline/job.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
using namespace debias::pipeline;
using json = nlohmann::json;

namespace {

fs::path write_job(const TempDir& tmp, const std::string& text, const std::string& name = "job.yaml") {
  const fs::path p = tmp.path() / name;
  std::ofstream(p) << text;
  return p;
}

const char* kSim = R"(dataset:
  kind: sim
  sim:
    sequences:
      - {name: a, path: {kind: loop, length: 100}}
      - {name: b, path: {length: 120}}
      - {name: c, ground_truth: false}
)";

const char* kKitti = R"(dataset:
  kind: kitti
  root: /data/kitti
  sequences: ['00', '01']
  test_sequences: ['11']
)";

std::vector<std::string> all_sequences(const Job& job) {
  auto out = training_sequences(job);
  for (const auto& s : test_sequences(job)) out.push_back(s);
  return out;
}

/// Every stage instance's hash: "odometry(a)" for per-sequence stages, "cv" for run-level ones.
std::map<std::string, std::string> hashes(const Job& job) {
  std::map<std::string, std::string> out;
  for (const auto& st : stage_graph()) {
    if (!st.per_sequence) {
      out[st.name] = job.hash(st.name);
      continue;
    }
    for (const auto& seq : all_sequences(job)) out[st.name + "(" + seq + ")"] = job.hash(st.name, seq);
  }
  return out;
}

/// The stage instances that read `node`, directly or not, in either job (a setting may move a
/// sequence between the training and the test set).
std::set<std::string> downstream(std::set<std::string> changed, const std::vector<const Job*>& jobs) {
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& st : stage_graph()) {
      for (const Job* job : jobs) {
        auto seqs = st.over == "training" ? training_sequences(*job)
                    : st.over == "test"   ? test_sequences(*job)
                                          : std::vector<std::string>{};
        auto add = [&](const std::string& node, const std::string& input) {
          if (changed.count(input) && !changed.count(node)) grew = changed.insert(node).second;
        };
        for (const auto& in : st.inputs) {
          const bool in_per_seq = std::find_if(stage_graph().begin(), stage_graph().end(), [&](const StageInfo& s) {
                                    return s.name == in && s.per_sequence;
                                  }) != stage_graph().end();
          if (st.per_sequence) {
            for (const auto& seq : all_sequences(*job)) add(st.name + "(" + seq + ")", in + "(" + seq + ")");
          } else if (in_per_seq) {
            for (const auto& seq : seqs) add(st.name, in + "(" + seq + ")");
          } else {
            add(st.name, in);
          }
        }
      }
    }
  }
  return changed;
}

/// Values to try instead of `value` for a setting with this schema, most likely valid first.
std::vector<std::string> candidates(const std::string& key, const json& schema, const json& value) {
  std::vector<std::string> out;
  if (key.size() >= 2 && key.substr(key.size() - 2) == "Tr") return {"[1,0,0,0, 0,1,0,0, 0,0,1,0.5]"};
  if (schema.contains("enum"))
    for (const auto& v : schema["enum"]) out.push_back(v.get<std::string>());
  if (schema.contains("oneOf")) {
    for (const auto& alt : schema["oneOf"])
      for (const auto& c : candidates(key, alt, value)) out.push_back(c);
  }
  if (schema.contains("const")) out.push_back(schema["const"].get<std::string>());
  const std::string type = schema.value("type", "");
  const double lo = schema.value("minimum", schema.value("exclusiveMinimum", -1e300));
  const double hi = schema.value("maximum", 1e300);
  if (type == "boolean") out.push_back(value.get<bool>() ? "false" : "true");
  if (type == "integer") {
    const long long v = value.is_number() ? value.get<long long>() : 0;
    if (v + 1 <= hi) out.push_back(std::to_string(v + 1));
    if (v - 1 >= lo) out.push_back(std::to_string(v - 1));
    out.push_back(std::to_string(static_cast<long long>(lo) + 7));
  }
  if (type == "number") {
    const double v = value.is_number() ? value.get<double>() : 0.0;
    for (double c : {v * 1.1, v * 0.9, v + 1.0, v + 0.1, std::min(1.0, hi), (lo + std::min(hi, lo + 10.0)) / 2}) {
      if (c != v && c <= hi && c > lo) {
        std::ostringstream s;
        s.precision(17);
        s << c;
        out.push_back(s.str());
      }
    }
  }
  if (type == "string") {
    for (const char* s : {"azimuth16", "normals3", "other", "/elsewhere/x.txt"}) out.push_back(s);
  }
  if (type == "array") {
    const json items = schema.value("items", json::object());
    if (items.contains("enum")) out.push_back("[" + items["enum"][0].get<std::string>() + "]");
    if (items.value("type", "") == "number") {
      out.push_back("[0.5]");
      out.push_back("[5, 10]");
    }
    if (items.value("type", "") == "string") out.push_back("['zz']");
  }
  return out;
}

std::string value_of(const Job& job, const std::string& key) {
  for (const auto& s : job_settings(job))
    if (s.key == key) return s.value;
  return "(absent)";
}

/// For each setting: a different valid value changes the hash of its stage and the stages after
/// it, and no other.
void walk_every_setting(const fs::path& path) {
  const Job base = load_job(path);
  const auto before = hashes(base);
  std::size_t walked = 0;
  for (const auto& s : job_settings(base)) {
    // The names of the sequences are covered by the tests below; another kind needs other keys.
    if (s.stage == "sequences" || s.key == "dataset.kind") continue;
    std::optional<Job> changed;
    std::string used;
    for (const auto& c : candidates(s.key, json::parse(s.schema), json::parse(s.value))) {
      try {
        Job j = load_job(path, {s.key + "=" + c});
        if (value_of(j, s.key) == s.value) continue;
        changed.emplace(std::move(j));
        used = c;
        break;
      } catch (const InputError&) {
      }
    }
    ASSERT_TRUE(changed) << s.key << ": no valid value other than " << s.value << " found";
    std::set<std::string> direct;
    for (const auto& [node, h] : before) {
      const auto open = node.find('(');
      const std::string stage = node.substr(0, open);
      const std::string seq = open == std::string::npos ? "" : node.substr(open + 1, node.size() - open - 2);
      if (stage == s.stage && (s.sequence.empty() || seq.empty() || seq == s.sequence)) direct.insert(node);
    }
    const auto expected = downstream(direct, {&base, &*changed});
    const auto after = hashes(*changed);
    for (const auto& [node, h] : before) {
      if (expected.count(node)) {
        EXPECT_NE(h, after.at(node)) << s.key << "=" << used << " left " << node << " unchanged";
      } else {
        EXPECT_EQ(h, after.at(node)) << s.key << "=" << used << " changed " << node;
      }
    }
    ++walked;
  }
  EXPECT_GT(walked, 50U);
}

}  // namespace

TEST(JobTables, EverySettingChangesItsStageAndTheStagesAfterIt) {
  TempDir tmp;
  walk_every_setting(write_job(tmp, kSim));
  walk_every_setting(write_job(tmp, kKitti, "kitti.yaml"));
}

TEST(JobTables, AddingASequenceLeavesTheOthersPerSequenceHashes) {
  TempDir tmp;
  const Job a = load_job(write_job(tmp, kSim));
  const Job b = load_job(write_job(tmp, std::string(kSim) + "      - {name: d, path: {length: 90}}\n", "more.yaml"));
  for (const auto& st : stage_graph()) {
    if (!st.per_sequence) continue;
    for (const char* seq : {"a", "b", "c"}) EXPECT_EQ(a.hash(st.name, seq), b.hash(st.name, seq)) << st.name << seq;
  }
  EXPECT_NE(a.hash("cv"), b.hash("cv"));  // d has ground truth: it enters the cross-validation
  const Job k = load_job(write_job(tmp, kKitti, "k.yaml"));
  const Job k2 = load_job(write_job(tmp, kKitti, "k.yaml"), {"dataset.sequences=['00', '01', '02']"});
  EXPECT_EQ(k.hash("odometry", "00"), k2.hash("odometry", "00"));
  EXPECT_NE(k.hash("cv_fit"), k2.hash("cv_fit"));
}

TEST(JobTables, MovingTheDatasetOrTheOutputChangesNoHash) {
  TempDir tmp;
  const auto p = write_job(tmp, kKitti);
  const auto a = hashes(load_job(p));
  EXPECT_EQ(a, hashes(load_job(p, {"dataset.root=/mnt/elsewhere/kitti", "output=/tmp/x", "threads=3"})));
}

TEST(JobTables, APerSequenceStageNeedsItsSequence) {
  TempDir tmp;
  const Job job = load_job(write_job(tmp, kSim));
  EXPECT_THROW((void)job.hash("odometry"), std::logic_error);
  EXPECT_THROW((void)job.hash("cv", "a"), std::logic_error);
  EXPECT_THROW((void)job.hash("nonsense"), std::logic_error);
}

TEST(JobTables, TheCommittedSchemaIsTheGeneratedOne) {
  std::ifstream in(fs::path(DEBIAS_SOURCE_DIR) / "schemas" / "job.schema.json");
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_TRUE(committed.str() == job_schema()) << "schemas/job.schema.json is out of date; regenerate it with\n"
                                                  "  ./build/debias schema > schemas/job.schema.json";
}

TEST(JobTables, EveryCommittedJobLoadsIncludingTheSuites) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(DEBIAS_SOURCE_DIR) / "jobs")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_job(e.path())) << e.path();
    ++n;
  }
  EXPECT_GT(n, 15U);
}

// The drifts of issue 17, each a key whose reader, check and schema disagreed.
TEST(JobTables, TheBoundsTheSchemaShowsAreWhatTheLoaderAccepts) {
  TempDir tmp;
  const auto p = write_job(tmp, kSim);
  // Bounds a cross-field check narrows (min_range < max_range, min_rings <= 2 ring_window + 1).
  const std::set<std::string> joint = {"stages.odometry.max_range", "stages.odometry.min_range",
                                       "stages.extract.min_rings", "stages.extract.ring_window"};
  for (const auto& s : job_settings(load_job(p))) {
    const json schema = json::parse(s.schema);
    if (schema.value("type", "") != "number" && schema.value("type", "") != "integer") continue;
    if (joint.count(s.key)) continue;
    for (const char* bound : {"minimum", "maximum"}) {
      if (!schema.contains(bound)) continue;
      std::ostringstream v;
      v.precision(17);
      v << schema[bound].get<double>();
      EXPECT_NO_THROW(load_job(p, {s.key + "=" + v.str()})) << s.key << "=" << v.str();
    }
    if (schema.contains("exclusiveMinimum")) {
      std::ostringstream v;
      v << schema["exclusiveMinimum"].get<double>();
      try {
        load_job(p, {s.key + "=" + v.str()});
        ADD_FAILURE() << s.key << "=" << v.str() << " accepted";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(s.key), std::string::npos) << e.what();
      }
    }
  }
}

TEST(JobTables, TheDriftsOfIssue17AreGone) {
  TempDir tmp;
  const auto p = write_job(tmp, kSim);
  // subset_size: the reader accepted 1, the GP needs 2.
  try {
    load_job(p, {"stages.cv.gp.subset_size=1"});
    ADD_FAILURE() << "subset_size 1 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stages.cv.gp.subset_size: expected"), std::string::npos) << e.what();
  }
  EXPECT_EQ(load_job(p, {"stages.cv.gp.subset_size=2"}).cv.gp.subset_size, 2);
  // The footprint's default combine can be written (both spellings).
  const Job base = load_job(p);
  for (const char* v : {"leading_edge", "leading-edge"}) {
    const Job j = load_job(p, {std::string("dataset.sim.biases.footprint.combine=") + v});
    EXPECT_EQ(j.dataset.sim.biases.footprint.combine, sim::FootprintCombine::kLeadingEdge);
    EXPECT_EQ(j.hash("extract", "a"), base.hash("extract", "a"));
  }
  // Every default is writable: the resolved job, written back key by key, is the same job.
  std::vector<std::string> sets;
  for (const auto& s : job_settings(base))
    if (s.value != "null" && s.stage != "sequences") sets.push_back(s.key + "=" + s.value);
  const Job again = load_job(p, sets);
  EXPECT_EQ(hashes(base), hashes(again));
  // voxel_size: the schema's minimum is the reader's.
  for (const auto& s : job_settings(base)) {
    if (s.key == "stages.odometry.voxel_size") {
      EXPECT_EQ(json::parse(s.schema).at("minimum"), 0.01);
    }
  }
  EXPECT_THROW(load_job(p, {"stages.odometry.voxel_size=0.009"}), InputError);
}

TEST(JobTables, ListElementsCanBeOverridden) {
  TempDir tmp;
  const auto p = write_job(tmp, kSim);
  const Job j = load_job(p, {"dataset.sim.sequences[1].world.density=2.5"});
  EXPECT_EQ(j.dataset.sim_sequences[1].world.density, 2.5);
  EXPECT_EQ(j.dataset.sim_sequences[0].world.density, 1.0);
  EXPECT_THROW(load_job(p, {"dataset.sim.sequences[7].max_frames=3"}), InputError);
}
