#include <gtest/gtest.h>

#include <fstream>

#include "debias/base/error.hpp"
#include "debias/pipeline/job.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
using namespace debias::pipeline;

namespace {
fs::path write_job(const TempDir& tmp, const std::string& text) {
  const fs::path p = tmp.path() / "job.yaml";
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const fs::path& p, const std::vector<std::string>& sets = {}) {
  try {
    load_job(p, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"(name: t
dataset:
  kind: sim
  sim:
    seed: 3
    sequences:
      - name: a
        path: {kind: loop, length: 100}
      - name: b
        poses: some/poses.txt
stages:
  odometry:
    max_iterations: 12
  cv:
    dofs: [z, pitch]
    features: {z: normals3, pitch: information6}
)";
}  // namespace

TEST(Job, EveryCommittedJobLoads) {
  std::size_t jobs = 0;
  bool smoke = false;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(DEBIAS_SOURCE_DIR) / "jobs")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_job(e.path())) << e.path();
    ++jobs;
    smoke = smoke || e.path().filename() == "smoke.yaml";
  }
  // An empty or moved jobs/ folder must not pass: the smoke job and the suite are committed.
  EXPECT_TRUE(smoke);
  EXPECT_GE(jobs, 10U);
}

TEST(Job, GoodJobFillsTheStructs) {
  TempDir tmp;
  const Job job = load_job(write_job(tmp, kGood));
  EXPECT_EQ(job.name, "t");
  EXPECT_EQ(job.dataset.kind, DatasetSpec::Kind::kSim);
  ASSERT_EQ(job.dataset.sim_sequences.size(), 2U);
  EXPECT_EQ(job.dataset.sim_sequences[0].path.kind, sim::PathKind::kLoop);
  EXPECT_EQ(job.dataset.sim_sequences[1].poses->string(), "some/poses.txt");
  EXPECT_EQ(job.odometry.max_iterations, 12);
  EXPECT_EQ(job.cv.dofs.size(), 2U);
  EXPECT_EQ(job.cv.features.at(Dof::kPitch), "information6");
  EXPECT_EQ(job.output, fs::path("results") / "t");
}

TEST(Job, ErrorsNameFileLineAndPath) {
  TempDir tmp;
  std::string text = kGood;
  text.replace(text.find("max_iterations: 12"), 18, "max_iterations: -3");
  const auto p = write_job(tmp, text);
  const std::string e = error_of(p);
  EXPECT_NE(e.find("job.yaml:13: stages.odometry.max_iterations: expected a positive integer, got -3"),
            std::string::npos)
      << e;
}

TEST(Job, UnknownKeysWrongTypesAndBadEnumsAreRejected) {
  TempDir tmp;
  std::string unknown = kGood;
  unknown += "  extract:\n    colour: red\n";
  EXPECT_NE(error_of(write_job(tmp, unknown)).find("stages.extract.colour: unknown key"), std::string::npos);
  std::string type = kGood;
  type.replace(type.find("seed: 3"), 7, "seed: [1]");
  EXPECT_NE(error_of(write_job(tmp, type)).find("dataset.sim.seed: expected a non-negative integer, got a list"),
            std::string::npos);
  std::string dof = kGood;
  dof.replace(dof.find("[z, pitch]"), 10, "[z, wobble]");
  EXPECT_NE(error_of(write_job(tmp, dof)).find("unknown degree of freedom 'wobble'"), std::string::npos);
  std::string feature = kGood;
  feature.replace(feature.find("pitch: information6"), 19, "pitch: normals3+spin");
  EXPECT_NE(error_of(write_job(tmp, feature)).find("stages.cv.features.pitch: feature set 'spin' in 'normals3+spin'"),
            std::string::npos)
      << error_of(write_job(tmp, feature));
  std::string inputs = kGood;
  inputs.replace(inputs.find("features:"), 9, "inputs: mean\n    features:");
  EXPECT_NE(error_of(write_job(tmp, inputs)).find("stages.cv.inputs: expected one of frame, window, got 'mean'"),
            std::string::npos)
      << error_of(write_job(tmp, inputs));
  std::string speeds = kGood;
  speeds.replace(speeds.find("max_iterations: 12"), 18, "max_iterations: 12\n    initial_speeds: [0, fast]");
  EXPECT_NE(error_of(write_job(tmp, speeds)).find("stages.odometry.initial_speeds: expected a list of numbers"),
            std::string::npos)
      << error_of(write_job(tmp, speeds));
  speeds = kGood;
  speeds.replace(speeds.find("max_iterations: 12"), 18, "max_iterations: 12\n    initial_speeds: [0, 10, 25.5]");
  EXPECT_EQ(load_job(write_job(tmp, speeds)).odometry.initial_speeds, (std::vector<double>{0, 10, 25.5}));
  std::string kind = kGood;
  kind.replace(kind.find("kind: sim"), 9, "kind: lidar");
  EXPECT_NE(
      error_of(write_job(tmp, kind)).find("dataset.kind: expected one of kitti, sim, folder, rosbag, got 'lidar'"),
      std::string::npos);
  EXPECT_NE(error_of(write_job(tmp, "dataset: {kind: kitti}\n")).find("needs 'root'"), std::string::npos);
  EXPECT_NE(error_of(write_job(tmp, "a: [1,\n")).find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of(tmp.path() / "missing.yaml").find("does not exist"), std::string::npos);
}

TEST(Job, OverridesApplyBeforeValidationAndChangeTheHash) {
  TempDir tmp;
  const auto p = write_job(tmp, kGood);
  const Job a = load_job(p);
  const Job b = load_job(p, {"stages.odometry.max_iterations=20", "output=/x/y"});
  EXPECT_EQ(b.odometry.max_iterations, 20);
  EXPECT_EQ(b.output, fs::path("/x/y"));
  EXPECT_EQ(a.hash("extract", "a"), b.hash("extract", "a"));  // extraction does not depend on odometry
  EXPECT_NE(a.hash("odometry", "a"), b.hash("odometry", "a"));
  EXPECT_NE(a.hash("cv"), b.hash("cv"));
  const Job c = load_job(p, {"threads=1"});
  EXPECT_EQ(a.hash("cv"), c.hash("cv"));  // the thread count does not change results
  EXPECT_NE(error_of(p, {"stages.odometry.max_iterations=0"}).find("expected a positive integer"), std::string::npos);
  EXPECT_NE(error_of(p, {"novalue"}).find("expected key.path=value"), std::string::npos);
}

TEST(Job, AnOverrideErrorCitesTheOverrideNotTheFile) {
  TempDir tmp;
  const auto p = write_job(tmp, kGood);
  const std::string bad = error_of(p, {"threads=1", "stages.odometry.max_iterations=-3"});
  EXPECT_EQ(bad.rfind("--set stages.odometry.max_iterations=-3: stages.odometry.max_iterations: expected", 0), 0U)
      << bad;
  const std::string typo = error_of(p, {"stages.odometri.max_iterations=3"});
  EXPECT_EQ(typo.rfind("--set stages.odometri.max_iterations=3: stages.odometri: unknown key", 0), 0U) << typo;
  const std::string whole = error_of(p, {"stages.odometry={max_iterations: -3}"});
  EXPECT_EQ(whole.rfind("--set stages.odometry={max_iterations: -3}: stages.odometry.max_iterations", 0), 0U) << whole;
  // An error in the file itself still names its line, even with an override elsewhere.
  const auto q = write_job(tmp, std::string(kGood) + "threads: -1\n");
  EXPECT_NE(error_of(q, {"stages.odometry.max_iterations=3"}).find("job.yaml:17: threads"), std::string::npos)
      << error_of(q, {"stages.odometry.max_iterations=3"});
}

TEST(Job, ATrThatIsNotFiniteOrInvertibleIsRejected) {
  TempDir tmp;
  const std::string job = "dataset: {kind: kitti, root: /r, sequences: ['00'], Tr: [";
  EXPECT_NE(error_of(write_job(tmp, job + "0,0,0,0, 0,0,0,0, 0,0,0,0]}\n")).find("dataset.Tr: Tr is singular"),
            std::string::npos);
  EXPECT_NE(error_of(write_job(tmp, job + ".nan,0,0,0, 0,1,0,0, 0,0,1,0]}\n")).find("12 finite numbers"),
            std::string::npos);
  EXPECT_NE(error_of(write_job(tmp, job + "a,0,0,0, 0,1,0,0, 0,0,1,0]}\n")).find("12 finite numbers"),
            std::string::npos);
  // A 4x4 matrix is read only with its homogeneous last row: nothing of a Tr is ignored.
  EXPECT_NE(error_of(write_job(tmp, job + "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,2]}\n")).find("end in the row 0 0 0 1"),
            std::string::npos);
  const Job four = load_job(write_job(tmp, job + "1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]}\n"));
  ASSERT_TRUE(four.dataset.Tr.has_value());
  EXPECT_EQ((*four.dataset.Tr)(2, 3), 0.5);
}

TEST(Job, CvInputShapingKeysAreReadAndChangeOnlyTheCvHash) {
  TempDir tmp;
  const auto p = write_job(tmp, kGood);
  const Job a = load_job(p);
  EXPECT_EQ(a.cv.slow_inputs, 101);  // the default
  EXPECT_EQ(a.cv.input_smoothing, 0);
  const Job off = load_job(p, {"stages.cv.slow_inputs=0"});
  EXPECT_EQ(off.cv.slow_inputs, 0);
  EXPECT_EQ(a.hash("errors", "a"), off.hash("errors", "a"));
  EXPECT_NE(a.hash("cv"), off.hash("cv"));  // a changed input shape refits the models
  const Job smooth = load_job(p, {"stages.cv.input_smoothing=5"});
  EXPECT_NE(a.hash("cv"), smooth.hash("cv"));
  EXPECT_NE(error_of(p, {"stages.cv.slow_inputs=-3"}).find("stages.cv.slow_inputs"), std::string::npos)
      << error_of(p, {"stages.cv.slow_inputs=-3"});
}

TEST(Job, FolderAndRosbagDatasetsListTheirSequences) {
  TempDir tmp;
  const std::string folder = R"(dataset:
  kind: folder
  root: /data/drives
  point_time: {unit: ns, reference: sweep_start}
  folder:
    sequences:
      - {name: a, scans: a/pcd, times: a/times.txt, poses: a/gt.tum}
      - {name: b, scans: /abs/b, rate_hz: 20}
)";
  const Job job = load_job(write_job(tmp, folder));
  ASSERT_EQ(job.dataset.folder_sequences.size(), 2U);
  EXPECT_EQ(job.dataset.resolve(job.dataset.folder_sequences[0].scans), fs::path("/data/drives/a/pcd"));
  EXPECT_EQ(job.dataset.resolve(job.dataset.folder_sequences[1].scans), fs::path("/abs/b"));
  EXPECT_EQ(job.dataset.point_time.unit, io::TimeUnit::kNanoseconds);
  EXPECT_EQ(training_sequences(job), std::vector<std::string>{"a"});
  EXPECT_EQ(test_sequences(job), std::vector<std::string>{"b"});
  // A sequence's settings enter only its own hashes.
  const Job faster = load_job(write_job(tmp, folder), {"dataset.folder.sequences[1].rate_hz=10"});
  EXPECT_EQ(job.hash("extract", "a"), faster.hash("extract", "a"));
  EXPECT_NE(job.hash("extract", "b"), faster.hash("extract", "b"));
  const auto p = write_job(tmp, folder);
  EXPECT_NE(error_of(p, {"dataset.folder.sequences[1].name=a"}).find("the name 'a' is given twice"), std::string::npos);
  EXPECT_NE(error_of(p, {"dataset.sequences=[\"00\"]"}).find("lists its sequences under folder.sequences"),
            std::string::npos);
  EXPECT_NE(error_of(p, {"dataset.folder.sequences[0].scan=x"}).find("scan"), std::string::npos);
  EXPECT_NE(error_of(p, {"dataset.point_time.unit=min"}).find("expected one of auto, s, ms, us, ns"),
            std::string::npos);
  EXPECT_NE(error_of(p, {"dataset.kind=sim"}).find("only allowed with kind: folder"), std::string::npos)
      << error_of(p, {"dataset.kind=sim"});
  const Job bag = load_job(write_job(tmp, R"(dataset:
  kind: rosbag
  rosbag:
    sequences:
      - {name: c, bag: c.bag, topic: /points, pose_topic: /odom}
      - {name: d, bag: d.bag, topic: /points}
)"));
  EXPECT_EQ(training_sequences(bag), std::vector<std::string>{"c"});
  EXPECT_EQ(test_sequences(bag), std::vector<std::string>{"d"});
  EXPECT_NE(
      error_of(write_job(tmp, "dataset:\n  kind: rosbag\n  rosbag:\n    sequences:\n      - {name: c, bag: c.bag}\n"))
          .find("'topic' is required"),
      std::string::npos);
}
