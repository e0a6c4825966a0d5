#pragma once
// A job: what dataset to run on, each stage's parameters, where results go. Loaded from YAML and
// validated once here; every stage gets plain structs. One field table per struct
// (src/pipeline/job_tables.cpp) drives the reader, the checks, the stage hashes, `debias config`
// and the generated schemas/job.schema.json.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "debias/cloud/extract.hpp"
#include "debias/correction/correction.hpp"
#include "debias/geometry/se3.hpp"
#include "debias/gp/model.hpp"
#include "debias/io/point_fields.hpp"
#include "debias/odometry/config.hpp"
#include "debias/sim/config.hpp"
#include "debias/sim/trajectory.hpp"

namespace debias::pipeline {

namespace fs = std::filesystem;

/// The world seed as written: `shared` (the sim seed), `per_sequence` (mixed with the sequence
/// name) or a number.
struct WorldSeedChoice {
  enum class Mode { kShared, kPerSequence, kExplicit } mode = Mode::kShared;
  std::uint64_t value = 0;
};

/// One simulated sequence: a trajectory (KITTI pose file or built-in path) driven by the simulator.
struct SimSequenceSpec {
  std::string name;
  std::optional<fs::path> poses;            ///< KITTI camera-0 pose file; else `path` is used
  std::optional<fs::path> calib;            ///< calib.txt for `poses` (default: beside it, else KITTI 00)
  sim::PathConfig path;                     ///< built-in path when `poses` is not given
  std::size_t max_frames = 0;               ///< 0 = every pose
  bool ground_truth = true;                 ///< false: treated like a test sequence (no gt used)
  sim::WorldConfig world;                   ///< the dataset's `sim.world`, with this sequence's `world:` overrides
  WorldSeedChoice world_seed_choice;        ///< as written (the dataset's unless overridden)
  std::optional<std::uint64_t> world_seed;  ///< resolved world seed; unset = the sim seed
};

/// One sequence of a `folder` dataset: a folder of scans (.bin, .pcd or .ply).
struct FolderSequenceSpec {
  std::string name;
  fs::path scans;                 ///< the folder of scans (below dataset.root when relative)
  std::optional<fs::path> times;  ///< one time a line in name order, or "name time" a line
  std::optional<fs::path> poses;  ///< ground truth, KITTI or TUM (told apart by its lines)
  double rate_hz = 10.0;          ///< frame rate without a times file
};

/// One sequence of a `rosbag` dataset: a sensor_msgs/PointCloud2 topic of a ROS 1 bag.
struct BagSequenceSpec {
  std::string name;
  fs::path bag;                   ///< below dataset.root when relative
  std::string topic;              ///< the PointCloud2 topic
  std::optional<fs::path> poses;  ///< ground truth file, KITTI (one pose a message) or TUM
  std::string pose_topic;         ///< or ground truth from a PoseStamped / Odometry topic of the bag
  [[nodiscard]] bool has_ground_truth() const { return poses || !pose_topic.empty(); }
};

struct DatasetSpec {
  enum class Kind { kKitti, kSim, kFolder, kRosbag };
  Kind kind = Kind::kSim;
  fs::path root;  ///< kitti: dataset root (sequences/, poses/); folder, rosbag: what relative paths start from
  std::vector<std::string> sequences;       ///< kitti: sequences to process
  std::vector<std::string> test_sequences;  ///< kitti: sequences without ground truth (apply flow)
  /// kitti: fallback calibration when calib.txt lacks Tr; folder, rosbag: the sensor -> ground
  /// truth (vehicle) frame extrinsic, identity when unset.
  std::optional<geometry::Mat4> Tr;
  /// KISS-ICP's fix for the KITTI vertical-angle calibration error (degrees; 0 = off, the
  /// paper's setting; KISS-ICP uses 0.205).
  double vertical_angle_correction_deg = 0.0;
  std::size_t max_frames = 0;  ///< kitti: cap frames per sequence (0 = all)
  sim::SimConfig sim;
  WorldSeedChoice world_seed;  ///< sim.world.seed
  std::vector<SimSequenceSpec> sim_sequences;
  std::vector<FolderSequenceSpec> folder_sequences;
  std::vector<BagSequenceSpec> bag_sequences;
  /// folder, rosbag: how per-point time fields are read (unit, reference resolved per sequence).
  io::PointTimeOptions point_time;
  /// `path` below `root` when relative and root is set.
  [[nodiscard]] fs::path resolve(const fs::path& path) const {
    return path.is_absolute() || root.empty() ? path : root / path;
  }
};

/// kitti, sim, folder or rosbag: the kind as a job spells it.
std::string to_string(DatasetSpec::Kind kind);

/// stages.extract.ground_keypoints when the job does not set it.
inline constexpr int kDefaultGroundKeypoints = 1000;

/// Beyond the paper, on by default: ground samples fix the odometry's z, roll and pitch, which the
/// paper's keypoints leave to few upward-facing planes (cloud::GroundSampleConfig; results/defaults.md).
inline cloud::ExtractionConfig default_extraction_config() {
  cloud::ExtractionConfig c;
  c.ground_samples.count = kDefaultGroundKeypoints;
  return c;
}

struct ExtractStage {
  cloud::ExtractionConfig config = default_extraction_config();
  bool auto_intensity = true;  ///< eps_I chosen per sequence
  bool auto_planarity = true;  ///< eps_p chosen per sequence
  double target_fraction = 0.05;
  double intensity_share = 0.25;
  int sample_frames = 10;         ///< frames sampled per sequence for auto thresholds
  std::size_t batch_frames = 32;  ///< frames processed in parallel between store writes
};

/// The six DOF of xi_err = [rho; phi] (docs/architecture.md): x, y, z, roll, pitch, yaw.
using correction::Dof;
using correction::dof_from_string;
using correction::to_string;

/// What a window error xi(tau) is regressed on: the features of frame tau alone (the paper) or
/// their mean over the kappa frames tau-kappa+1..tau the window's error accumulated over.
enum class InputWindow { kFrame, kKappa };
InputWindow input_window_from_string(const std::string& s);
std::string to_string(InputWindow w);

/// Beyond the paper: what the `constant` correction candidate predicts for a window. per_window:
/// the training windows' mean error, the same for every window. per_metre: the training errors'
/// rate per metre the odometry travelled (sum of errors / sum of window lengths) times the window's
/// own length, so a slow or stopped stretch gets a small correction and a fast one a large one: the
/// sensor's biases drift the odometry per metre driven, not per frame (results/suite/README.md).
enum class ConstantModel { kPerWindow, kPerMetre };
ConstantModel constant_model_from_string(const std::string& s);
std::string to_string(ConstantModel m);

struct CvStage {
  std::vector<Dof> dofs = {Dof::kZ, Dof::kRoll, Dof::kPitch};
  /// Every DOF has one, so that which DOF are corrected does not change what a fit sees.
  std::map<Dof, std::string> features = {{Dof::kX, "normals3"},     {Dof::kY, "normals3"},     {Dof::kZ, "normals3"},
                                         {Dof::kRoll, "azimuth16"}, {Dof::kPitch, "normals3"}, {Dof::kYaw, "normals3"}};
  gp::GpConfig gp;
  /// Beyond the paper: each predicted row m is shrunk to m * m^2 / (m^2 + variance_gate * var),
  /// var the GP's latent predictive variance there, so a correction fades where the model is
  /// unsure (0 = off, the paper's setting). The default is what keeps every configuration of the
  /// benchmark suite from being made worse (results/suite/README.md).
  double variance_gate = 2.0;
  /// Beyond the paper: per fold and DOF, apply the GP only where cross-validation on the
  /// training sequences shows it leaves less slow error than a constant or no correction
  /// (model_selection.hpp). false applies the GP everywhere, the paper's setting.
  bool select_by_inner_cv = true;
  /// Beyond the paper: inputs averaged over the window (see InputWindow); kFrame is the paper's.
  InputWindow inputs = InputWindow::kKappa;
  /// Beyond the paper: before the window, each per-frame input is replaced by its centred moving
  /// average over this many frames (0 or 1 = off, the paper's setting). The slow part of the
  /// errors follows the slow part of the inputs (diagnosis.md); a correction is applied offline,
  /// so the odometry's later frames are known.
  int input_smoothing = 0;
  /// Beyond the paper: each window's inputs are followed by the same features averaged over this
  /// many frames centred on the window's last frame (0 or 1 = off, the paper's setting). Unlike
  /// input_smoothing the short-scale inputs stay, so the ARD kernel can use both: the window
  /// errors' slow part follows the slow part of the odometry's velocity (scripts/lowpass_r2.py),
  /// their fast part the rates. Offline, like input_smoothing: later frames are known
  /// (results/defaults.md).
  int slow_inputs = 101;
  /// Beyond the paper: training targets are clipped to median +- target_clip * 1.4826 MAD of
  /// the pooled training errors per DOF, so that transient registration failures (the errors'
  /// heavy tails) do not become the "bias" the GP learns. 0 = off, the paper's setting.
  double target_clip = 3.0;
  /// Beyond the paper: see ConstantModel.
  ConstantModel constant = ConstantModel::kPerMetre;
  /// Model selection: the paired t statistic of the inner-CV gain a correction needs over no
  /// correction. 1 is the one-standard-error rule (Hastie et al., ESL 7.10); 2 is stricter.
  double selection_min_t = 1.0;
  /// Model selection, do no harm: a candidate is admissible only if no inner held-out sequence's
  /// drift grows by more than this fraction (0 = none may get worse).
  double selection_max_harm = 0.0;
  /// Model selection, do no harm for the held-out sequence: the predictive upper bound of its
  /// relative drift change (Student-t at this level over the inner sequences' changes) must stay
  /// within selection_max_harm as well. 0.5 checks the mean alone.
  double selection_harm_level = 0.9;
  /// Model selection: the factors each candidate is tried at (shrinkage toward no correction
  /// where a full correction would overshoot on some training sequences).
  std::vector<double> selection_scales = {0.125, 0.25, 0.5, 0.75, 1.0};
  /// Model selection: with fewer training sequences a DOF is left uncorrected (with its reason);
  /// an inner cross-validation over two sequences cannot show that a correction does no harm.
  int selection_min_sequences = 3;
  /// Model selection: a step of the coordinate ascent (one DOF's candidate changed) must move the
  /// inner held-out sequences' drift by a mean relative change of at least this, besides raising
  /// the joint gain: a DOF whose correction does not move the inner drives (roll on straight
  /// drives) is then not taken on a rounding difference and applied untested to a drive that
  /// turns (results/suite/README.md, worlds-mixed-speed).
  double selection_min_step = 0.005;
  /// Do no harm beyond what was tested: where a correction would move the trajectory it corrects
  /// (correction_effect: its t_err against the uncorrected odometry) by more than this times the
  /// largest effect it had on an inner held-out sequence, it is scaled back to that. 0 = off.
  /// At 2 it is a guard against gross extrapolation only: over the suite's folds the correction
  /// moved the held-out drive by at most 1.73 times what it moved an inner one (KITTI 01's
  /// straight highway), and at 1 it would cut sound corrections (results/suite/README.md).
  double selection_effect_limit = 2.0;
  /// Model selection: the inner CV scores its candidates as the variance gate will apply them (a
  /// GP's rows shrunk by each inner GP's own predictive variance), and the gate then shrinks GP
  /// choices only, not constants. Off by default (the inner CV scores ungated candidates, and the
  /// gate shrinks every choice: more cautious than what was validated). On the suite it raises
  /// the mean capture of the oracle from 22 to 31 % but fails the do-no-harm checks on four of
  /// seventeen configurations (a sequence of worlds-six +80 %, worlds-ideal +58 %,
  /// shared-six-small +15 %; worlds-default's total +1.3 %; results/suite/exploration.md).
  bool selection_gated = false;
};

/// Beyond the paper: the sensor's per-laser errors learned on the training drives at their
/// ground truth, and each held-out drive's odometry run again with them (stage_calibrate.cpp).
/// Off by default: over the suite (at scale 0.5) it raises the mean capture of the oracle from 22
/// to 26 % within every do-no-harm check, but with little margin (worlds-turns: a held-out drive
/// whose four training drives all gained at least 43 %, t 11, gets 6 % worse, 13 % at scale 1,
/// which no test on the training drives can see), at n(n-1) extra odometry runs a job
/// (results/suite/calibration.md).
struct CalibrateStage {
  /// On since session 17: over the suite's seventeen simulated configurations the stage lifts
  /// the mean capture of the oracle's gain from 22 to 39 % with every configuration within the
  /// do-no-harm checks (results/suite/calibration.md). Its cost is n(n-1) + n extra odometry
  /// runs for n training drives (plus one per drive without ground truth); the real-KITTI jobs
  /// turn it off until it is measured on real ground truth.
  bool enabled = true;
  double gate = 0.5;  ///< [m] match distance at a ground-truth pose (the residuals are the sensor's error)
  int passes = 2;     ///< over each drive at its truth, each corrected by the drive's estimate from the last
  /// [m] keypoints nearer than this teach no laser (0 = all). Within a few metres the lowest
  /// rings' ground normals, computed across rings, are tilted by the lifts to be learned: on the
  /// suite's almost ideal sensor they taught those rings +5 mrad and -9 cm at the true poses,
  /// 0.16 mrad and 1 cm with 8 m (checked against the simulator's own errors); over the suite
  /// it also removed the held-out drive the calibration made worse (results/suite/calibration.md).
  double min_range = 8.0;
  /// [m] > 0: a keypoint's residual is taken against the plane fitted to the map's points within
  /// this radius of its match (many frames and rings) instead of its own normal, computed in its
  /// scan across neighbouring rings whose differing lifts tilt it (LidarOdometry::AtPose). Off:
  /// at 0.5 m it learns the elevation errors closer to the simulator's (84 of 107 ring quarters
  /// over the suite) but the calibrated odometry, whose normals stay the scan's, fails two
  /// configurations' do-no-harm checks (results/suite/calibration.md, session 19).
  double plane_radius = 0.0;
  double max_harm = 0.05;   ///< no training drive's drift may grow by more than this fraction with it
  double min_t = 1.0;       ///< paired t of the training drives' mean relative drift gain
  double harm_level = 0.9;  ///< level of the predictive bound on a new drive's change (within max_harm)
  int min_sequences = 3;    ///< training sequences needed (the held-out one included)
  /// The correct stage: where both are applicable, the one with the larger inner gain (the
  /// calibration's over its nested runs, the GP correction's over the cv stage's inner folds);
  /// false: the calibration wherever it is accepted.
  bool compare_with_gp = true;
  /// The calibrated odometry is applied at this fraction of its change of each frame-to-frame
  /// motion (correction::blend_motions). Whole (1) since min_range: with the near rings' artifact
  /// every configuration of the suite kept the do-no-harm checks only at 0.5 (worlds-turns' 08
  /// +13 % at 1), without it at 1 as well (results/suite/calibration.md). The nested runs are
  /// tested as applied: each training drive's plain odometry moved this fraction toward its
  /// candidate trajectory.
  double scale = 1.0;
  /// The correct stage weighs a second candidate beside the calibrated odometry: it corrected by
  /// the remaining window error per metre on the corrected DOF of the training drives that climb
  /// like it (their nested runs' errors over their windows' lengths, as stages.cv.constant:
  /// per_metre), tested on those nested runs the same way; the one with the larger inner gain is
  /// the calibration's. Taken only where the calibration alone helps the training drives on
  /// average (refine_decision). On since session 18: it lifts the suite's mean capture of the
  /// oracle's gain from 40 to 53 % over 28 configurations, every one within the do-no-harm
  /// checks, the last four held out (results/suite/calibration.md).
  bool constant = true;
  /// The constant's rate per DOF: the median training drive's, shrunk toward zero by how much
  /// the drives disagree (pooled_error_rate); false: their pooled rate as it is (before session
  /// 18; made a stress configuration's drive 15 % worse, an odometry failure setting the mean).
  bool constant_shrink = true;
  /// The constant is learned from the training drives climbing within this factor of the drive
  /// it corrects, either way (drives_climbing_alike; two needed); 0: every training drive. On
  /// slopes the remaining error per metre is another one: learned on all, it made a hills drive,
  /// a steep KITTI 08 stretch and a flat drive among hills drives worse. 4: over the suite 4 to
  /// 10 capture the same, 3 and below less, every drive fails three configurations.
  double constant_domain_ratio = 4.0;
};

struct MapStage {
  double resolution = 0.2;
  double max_range = 40.0;
  std::size_t every_kth_frame = 1;
  bool keypoints_only = false;
};

/// What a scheduler gives one work unit of `debias submit`. One default for every kind of unit
/// (the field tables take a struct's own initializers as the defaults), sized from the costs
/// measured in results/cluster.md: the largest KITTI sequence, fold or finish needs well under
/// 1 GiB and 20 minutes of 2 cores.
struct UnitResources {
  int cpus = 2;
  int memory_mb = 1024;
  int time_minutes = 60;
};

/// The `cluster:` block: resources per kind of work unit, and whether the last unit maps.
struct ClusterSpec {
  UnitResources sequence;  ///< extract, odometry and errors of one sequence
  UnitResources fold;      ///< one cv fold (all its DOF)
  UnitResources finish;    ///< cv merge, correct, train, apply, report, diagnose (map)
  bool map = false;
};

struct Job {
  std::string name;
  fs::path source;  ///< the YAML file it came from
  fs::path output;  ///< results/<job> by default
  int threads = 0;  ///< 0 = all cores
  DatasetSpec dataset;
  ExtractStage extract;
  odometry::OdometryConfig odometry;
  int kappa = 10;
  CvStage cv;
  CalibrateStage calibrate;
  MapStage map;
  ClusterSpec cluster;

  [[nodiscard]] fs::path store_dir() const { return output / "store"; }
  [[nodiscard]] fs::path store_path(const std::string& seq) const { return store_dir() / (seq + ".h5"); }
  /// Fingerprint of everything that determines a run-level stage's output (cv, cv_fit, correct,
  /// train, apply, report, diagnose): its settings, those of the stages before it, and the
  /// per-sequence hashes of the sequences that enter it. Throws std::logic_error for a
  /// per-sequence stage.
  [[nodiscard]] std::string hash(const std::string& stage) const;
  /// Fingerprint of a per-sequence stage (extract, odometry, errors, map) of one sequence: that
  /// sequence's identity and settings and the stage settings, not the dataset root or the other
  /// sequences. The input files' content enters on top of it (the store's business).
  [[nodiscard]] std::string hash(const std::string& stage, const std::string& sequence) const;
};

/// A stage of the hash graph: per sequence or over the run, and the stages it reads.
struct StageInfo {
  std::string name;
  bool per_sequence = false;
  std::vector<std::string> inputs;
  /// A run-level stage reading per-sequence ones reads those of these sequences: "training"
  /// (with ground truth) or "test" (without).
  std::string over;
  /// Raised when a change of the stage's code changes what it writes for the same settings and
  /// inputs, so stores written before recompute it (and, through its key, what reads it); 0 adds
  /// nothing to the key. Settings, inputs and this make the skip key; the software version
  /// invalidates every stage at once.
  int revision = 0;
};
/// Every stage with a hash, each after the stages it reads.
const std::vector<StageInfo>& stage_graph();
/// One stage of stage_graph() by name; throws std::logic_error for an unknown one.
const StageInfo& stage_info(const std::string& stage);

/// Sequences with ground truth (what cv and train learn from) and those without, in job order.
std::vector<std::string> training_sequences(const Job& job);
std::vector<std::string> test_sequences(const Job& job);

/// One resolved setting of a job, as `debias config` prints it. Values are JSON text.
struct Setting {
  std::string key;       ///< YAML path, e.g. stages.odometry.voxel_size or dataset.sim.sequences[0].name
  std::string value;     ///< resolved value
  std::string fallback;  ///< the struct's default
  std::string schema;    ///< JSON schema of the value (type, range, allowed values)
  std::string range;     ///< the same, for people: "[0.01, 100]", "vfe | exact | subset"
  std::string doc;
  std::string stage;     ///< the hash it enters; "" = does not change results; "sequences" = names sequences
  std::string sequence;  ///< the sequence it belongs to; "" = every sequence
};
std::vector<Setting> job_settings(const Job& job);

/// The JSON schema of a job file (schemas/job.schema.json), generated from the field tables.
std::string job_schema();

/// Loads and validates a job. `overrides` are "key.path=value" strings (e.g. dataset.root=/data)
/// applied before validation. Every error is an InputError "<file>:<line>: <yaml.path>: <what>".
Job load_job(const fs::path& path, const std::vector<std::string>& overrides = {});

}  // namespace debias::pipeline
