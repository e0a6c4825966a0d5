// The job file's field tables. Each entry: YAML key, member, range, one-line doc; the default is
// the struct's. The stage an entry's subtree enters is set on the `nested` entry that reaches it
// ("extract" for everything that makes a sequence's scans), overridden where a key differs.
#include "job_tables.hpp"

#include <cmath>

#include "inputs.hpp"

namespace debias::pipeline {
namespace {

using namespace fields;
using sim::FootprintCombine;

constexpr long long kUnbounded = 1LL << 53;
// Stage markers besides the stage names: settings that do not change results, and the names
// that make up the set of sequences.
const std::string kNoHash;
const std::string kSequences = "sequences";

const Names<DatasetSpec::Kind> kKinds{{{DatasetSpec::Kind::kKitti, {"kitti"}},
                                       {DatasetSpec::Kind::kSim, {"sim"}},
                                       {DatasetSpec::Kind::kFolder, {"folder"}},
                                       {DatasetSpec::Kind::kRosbag, {"rosbag"}}}};
const Names<io::TimeUnit> kTimeUnits{{{io::TimeUnit::kAuto, {"auto"}},
                                      {io::TimeUnit::kSeconds, {"s"}},
                                      {io::TimeUnit::kMilliseconds, {"ms"}},
                                      {io::TimeUnit::kMicroseconds, {"us"}},
                                      {io::TimeUnit::kNanoseconds, {"ns"}}}};
const Names<io::TimeReference> kTimeReferences{{{io::TimeReference::kAuto, {"auto"}},
                                                {io::TimeReference::kStamp, {"stamp"}},
                                                {io::TimeReference::kSweepStart, {"sweep_start"}}}};
const Names<sim::SensorModel>& kSensors = sim::sensor_model_names();
const Names<FootprintCombine>& kCombines = sim::footprint_combine_names();
const Names<sim::Scene>& kScenes = sim::scene_names();
const Names<sim::PathKind>& kPaths = sim::path_kind_names();
const Names<cloud::NeighbourSearch> kSearches{
    {{cloud::NeighbourSearch::kRangeImage, {"range_image"}}, {cloud::NeighbourSearch::kKdTree, {"kdtree"}}}};
const Names<odometry::SolverKind> kSolvers{
    {{odometry::SolverKind::kGaussNewton, {"gauss_newton"}}, {odometry::SolverKind::kCeres, {"ceres"}}}};
const Names<odometry::NormalSource> kNormals{
    {{odometry::NormalSource::kKeypoint, {"keypoint"}}, {odometry::NormalSource::kMap, {"map"}}}};
const Names<gp::Method>& kMethods = gp::method_names();
const Names<gp::SubsetPredict>& kSubsetPredicts = gp::subset_predict_names();
const Names<bool> kSelections{{{true, {"inner_cv"}}, {false, {"always_gp"}}}};

// --- leaves that no generic entry fits ---

template <class S, class A>
Field<S> path(std::string key, A a, std::string doc) {
  return leaf<S>(
      std::move(key), a, json{{"type", "string"}}, std::move(doc),
      [](YamlReader& r, const std::string& k, auto& out) {
        std::string v;
        r.optional_string(k, v);
        if (!v.empty()) out = fs::path(v);
      },
      [](const auto& v) -> json {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, fs::path>) {
          return v.string();
        } else {
          return v ? json(v->string()) : json();
        }
      });
}

/// eps_I or eps_p: a number, or `auto` (chosen per sequence for the target fraction).
template <double cloud::ExtractionConfig::*M, bool ExtractStage::*Auto>
Field<ExtractStage> threshold(std::string key, double min, std::string doc) {
  const json type = {{"oneOf", json::array({{{"const", "auto"}}, number_schema("number", min, 1e12, false)})}};
  return leaf<ExtractStage>(
      std::move(key), [](auto& s) -> auto& { return s; }, type, std::move(doc),
      [min](YamlReader& r, const std::string& k, ExtractStage& s) {
        s.*Auto = r.optional_double_or_auto(k, s.config.*M, min, 1e12, s.*Auto);
      },
      [](const ExtractStage& s) { return s.*Auto ? json("auto") : json(s.config.*M); });
}

geometry::Mat4 read_Tr(YamlReader& r, const std::string& key) {
  const auto n = r.node()[key];
  if (!n.IsSequence() || (n.size() != 12 && n.size() != 16)) r.fail(n, key, "expected 12 numbers (3x4 row-major)");
  geometry::Mat4 T = geometry::Mat4::Identity();
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
      r.fail(n, key, "expected 12 finite numbers (3x4 row-major)");
    }
    T(static_cast<int>(i / 4), static_cast<int>(i % 4)) = v;
  }
  // 16 numbers are a whole 4x4 matrix: read only when its last row is the homogeneous one.
  if (T.row(3) != geometry::Mat4::Identity().row(3)) r.fail(n, key, "a 4x4 Tr must end in the row 0 0 0 1");
  const double det = T.topLeftCorner<3, 3>().determinant();
  if (!(std::abs(det) > 1e-6)) r.fail(n, key, "Tr is singular (det of its 3x3 part = " + std::to_string(det) + ")");
  return T;
}

Field<DatasetSpec> tr_field() {
  const json type = {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 12}, {"maxItems", 12}};
  return leaf<DatasetSpec>(
      "Tr", &DatasetSpec::Tr, type,
      "kitti: fallback velodyne->camera calibration (3x4 row-major) when calib.txt has no Tr; folder, rosbag: "
      "the sensor->ground truth frame extrinsic (identity when unset)",
      [](YamlReader& r, const std::string& k, std::optional<geometry::Mat4>& out) {
        r.mark_seen(k);
        if (r.has(k) && !r.node()[k].IsNull()) out = read_Tr(r, k);
      },
      [](const std::optional<geometry::Mat4>& T) {
        if (!T) return json();
        json v = json::array();
        for (int i = 0; i < 12; ++i) v.push_back((*T)(i / 4, i % 4));
        return v;
      });
}

template <class S, class A>
Field<S> world_seed(A a) {
  const json type = {{"oneOf", json::array({{{"enum", {"shared", "per_sequence"}}}, int_schema({0, kUnbounded})})}};
  return leaf<S>(
      "seed", a, type,
      "seed of the world alone (sensor calibration and noise keep sim.seed): shared = sim.seed, so every sequence "
      "starts in the same district; per_sequence = sim.seed mixed with the sequence name; or a number",
      [](YamlReader& r, const std::string& k, WorldSeedChoice& out) {
        r.mark_seen(k);
        if (!r.has(k) || r.node()[k].IsNull()) return;
        const auto n = r.node()[k];
        const std::string v = n.IsScalar() ? n.as<std::string>() : std::string();
        long long number = 0;
        if (v == "shared") {
          out = {WorldSeedChoice::Mode::kShared, 0};
        } else if (v == "per_sequence") {
          out = {WorldSeedChoice::Mode::kPerSequence, 0};
        } else if (n.IsScalar() && YAML::convert<long long>::decode(n, number) && number >= 0) {
          out = {WorldSeedChoice::Mode::kExplicit, static_cast<std::uint64_t>(number)};
        } else {
          r.fail(n, k, "expected shared, per_sequence or a non-negative integer, got '" + v + "'");
        }
      },
      [](const WorldSeedChoice& c) {
        if (c.mode == WorldSeedChoice::Mode::kShared) return json("shared");
        if (c.mode == WorldSeedChoice::Mode::kPerSequence) return json("per_sequence");
        return json(c.value);
      });
}

// --- the simulator (dataset.sim) ---

const FieldTable<sim::SensorConfig>& sensor_table() {
  using C = sim::SensorConfig;
  static const FieldTable<C> t{{
      choice<C>("model", &C::model, kSensors, "the simulated Velodyne's laser layout"),
      integer<C>("azimuth_steps", &C::azimuth_steps, {0, 100000},
                 "firings per revolution per laser; 0 = the model's own (HDL-64E: 2000)"),
      number<C>("rate_hz", &C::rate_hz, {0.0, 100.0, true}, "revolutions per second (KITTI: 10)"),
      number<C>("min_range", &C::min_range, {0.0, 100.0}, "returns closer are discarded [m]"),
      number<C>("max_range", &C::max_range, {1.0, 1000.0}, "nominal maximum range [m]"),
      number<C>("range_noise_sigma", &C::range_noise_sigma, {0.0, 1.0}, "zero-mean Gaussian range noise [m]"),
      number<C>("dropout_probability", &C::dropout_probability, {0.0, 1.0}, "random loss of a return"),
      number<C>("min_intensity", &C::min_intensity, {0.0, 1.0}, "returns with less received intensity are lost"),
      number<C>("cos_weight", &C::cos_weight, {0.0, 1.0}, "weight of cos(incidence) in the received intensity"),
      number<C>("reflectance_gain", &C::reflectance_gain, {0.0, 100.0, true},
                "maps received intensity onto the written reflectance"),
      number<C>("range_attenuation", &C::range_attenuation, {0.0, 1e6, true},
                "intensity falls off as exp(-range / this) [m]"),
  }};
  return t;
}

const FieldTable<sim::BiasConfig>& biases_table() {
  using B = sim::BiasConfig;
  using Cal = sim::CalibrationBias;
  using Fp = sim::FootprintBias;
  using Rw = sim::RangeWalkBias;
  using Md = sim::MotionDistortion;
  static const FieldTable<Cal> calibration{{
      flag<Cal>("enabled", &Cal::enabled, "per-laser calibration error"),
      number<Cal>("elevation_sigma_deg", &Cal::elevation_sigma_deg, {0.0, 5.0}, "per-laser elevation offset sigma"),
      number<Cal>("range_sigma", &Cal::range_sigma, {0.0, 1.0}, "per-laser range offset sigma [m]"),
      number<Cal>("azimuth_sigma_deg", &Cal::azimuth_sigma_deg, {0.0, 5.0}, "per-laser azimuth offset sigma"),
  }};
  static const FieldTable<Fp> footprint{{
      flag<Fp>("enabled", &Fp::enabled, "beam divergence: a footprint of sub-rays per return"),
      number<Fp>("divergence_mrad", &Fp::divergence_mrad, {0.0, 100.0}, "full cone angle of the beam"),
      integer<Fp>("rings", &Fp::rings, {0, 8}, "rings of sub-rays around the central ray"),
      integer<Fp>("rays_per_ring", &Fp::rays_per_ring, {1, 64}, "sub-rays per ring"),
      choice<Fp>("combine", &Fp::combine, kCombines, "how the sub-ray returns become one range"),
      number<Fp>("leading_edge_fraction", &Fp::leading_edge_fraction, {0.0, 1.0, true},
                 "leading_edge: the cumulative energy fraction where the pulse fires"),
  }};
  static const FieldTable<Rw> range_walk{{
      flag<Rw>("enabled", &Rw::enabled, "range walk: dark returns read long"),
      number<Rw>("walk_m", &Rw::walk_m, {0.0, 1.0}, "range added at zero intensity [m]"),
      number<Rw>("exponent", &Rw::exponent, {0.0, 10.0}, "walk_m * (1 - intensity)^exponent"),
  }};
  static const FieldTable<Md> motion{{flag<Md>("enabled", &Md::enabled, "points timed across the sweep")}};
  Field<B> preset;
  preset.key = "preset";
  preset.doc = "all or none: every bias on or off before the keys below";
  preset.read = [](YamlReader& r, B& b) {
    std::string p;
    r.optional_string("preset", p, {"all", "none"});
    if (p == "all") b = B::all();
    if (p == "none") b = B::none();
  };
  preset.visit = [](const B&, const Where&, const LeafVisitor&) {};  // resolved into the keys below
  preset.schema = [doc = preset.doc] { return json{{"enum", {"all", "none"}}, {"description", doc}}; };
  static const FieldTable<B> t{{
      preset,
      nested<B>("calibration", &B::calibration, calibration, "per-laser calibration error"),
      nested<B>("footprint", &B::footprint, footprint, "beam divergence (mixed pixels, grazing incidence)"),
      nested<B>("range_walk", &B::range_walk, range_walk, "intensity-dependent range walk"),
      nested<B>("motion_distortion", &B::motion, motion, "motion distortion within a sweep"),
  }};
  return t;
}

/// The world keys, for the dataset's sim.world (S = DatasetSpec) and a sequence's overrides
/// (S = SimSequenceSpec).
template <class S, class W, class Seed>
FieldTable<S> world_table(W w, Seed seed) {
  using C = sim::WorldConfig;
  static const FieldTable<C> world{{
      choice<C>("scene", &C::scene, kScenes,
                "street: districts drawn per cell; tunnel, open_field, highway: that place along the whole track"),
      number<C>("density", &C::density, {0.0, 10.0}, "scales object counts"),
      number<C>("road_half_width", &C::road_half_width, {1.0, 50.0}, "kept free of objects [m]"),
      number<C>("district_size", &C::district_size, {10.0, 10000.0}, "cells that pick the kind of place [m]"),
      number<C>("tunnel_height", &C::tunnel_height, {3.0, 50.0}, "ceiling above the road centre [m] (tunnel)"),
      number<C>("tunnel_walkway", &C::tunnel_walkway, {0.0, 10.0}, "walkway between road and wall [m] (tunnel)"),
      number<C>("sensor_height", &C::sensor_height, {0.1, 10.0}, "velodyne above the road [m]"),
      number<C>("crown_slope", &C::crown_slope, {0.0, 0.5}, "road cross-slope either side of the centre"),
      number<C>("curb_height", &C::curb_height, {0.0, 1.0}, "sidewalk above the road edge [m]"),
      number<C>("sidewalk_width", &C::sidewalk_width, {0.0, 20.0}, "[m]"),
      number<C>("ground_fine_extent", &C::ground_fine_extent, {1.0, 1000.0}, "half-width of the fine ground [m]"),
      number<C>("ground_extent", &C::ground_extent, {1.0, 10000.0}, "half-width of the coarse terrain [m]"),
      number<C>("object_cell", &C::object_cell, {1.0, 1000.0}, "cell of the hash that places objects [m]"),
  }};
  FieldTable<S> t;
  for (const auto& f : world.fields) {
    Field<S> g;
    g.key = f.key;
    g.doc = f.doc;
    g.read = [w, read = f.read](YamlReader& r, S& s) { read(r, access(w, s)); };
    g.visit = [w, visit = f.visit](const S& s, const Where& at, const LeafVisitor& v) { visit(access(w, s), at, v); };
    g.schema = f.schema;
    t.fields.push_back(g);
  }
  t.fields.push_back(world_seed<S>(seed));
  return t;
}

const FieldTable<sim::PathConfig>& path_table() {
  using P = sim::PathConfig;
  static const FieldTable<P> t{{
      choice<P>("kind", &P::kind, kPaths,
                "straight, loop (a circle back to the start), hills, or stop_and_go (stops, creeping, a reverse, "
                "a turn on the spot)"),
      number<P>("length", &P::length, {1.0, 1e6}, "[m]"),
      number<P>("speed", &P::speed, {0.0, 100.0, true}, "[m/s]"),
      number<P>("rate_hz", &P::rate_hz, {0.0, 100.0, true}, "frame rate"),
      number<P>("hill_amplitude", &P::hill_amplitude, {0.0, 100.0}, "hills: height amplitude [m]"),
      number<P>("hill_wavelength", &P::hill_wavelength, {1.0, 1e5}, "hills: wavelength [m]"),
      number<P>("stop_seconds", &P::stop_seconds, {0.0, 600.0}, "stop_and_go: how long each stop stands still [s]"),
      number<P>("turn_ramp_seconds", &P::turn_ramp_seconds, {0.0, 2.0},
                "stop_and_go: the turn on the spot's yaw-rate ramp [s]; 0 = a step (a skid-steer robot)"),
  }};
  return t;
}

const FieldTable<SimSequenceSpec>& sequence_table() {
  using Q = SimSequenceSpec;
  static const FieldTable<Q> world = world_table<Q>(
      [](auto& q) -> auto& { return q.world; }, [](auto& q) -> auto& { return q.world_seed_choice; });
  static const FieldTable<Q> t{{
      text<Q>("name", &Q::name, "the sequence's name in the store and results").in_stage(kSequences).needed(),
      path<Q>("poses", &Q::poses, "KITTI camera-0 pose file driving the simulator (else `path`)")
          .in_stage(kNoHash),  // enters through the file's identity
      path<Q>("calib", &Q::calib, "calib.txt for `poses` (default: beside it, else KITTI 00)").in_stage(kNoHash),
      nested<Q>("path", &Q::path, path_table(), "built-in path when `poses` is not given"),
      integer<Q>("max_frames", &Q::max_frames, {0, kUnbounded}, "0 = every pose"),
      flag<Q>("ground_truth", &Q::ground_truth, "false: treated like a test sequence (no ground truth used)")
          .in_stage("errors"),
      nested<Q>(
          "world", [](auto& q) -> auto& { return q; }, world, "overrides of the dataset's sim.world"),
  }};
  return t;
}

const FieldTable<DatasetSpec>& sim_table() {
  using D = DatasetSpec;
  static const FieldTable<D> world = world_table<D>(
      [](auto& d) -> auto& { return d.sim.world; }, [](auto& d) -> auto& { return d.world_seed; });
  auto init = [](const D& d, SimSequenceSpec& q) {
    q.world = d.sim.world;
    q.world_seed_choice = d.world_seed;
  };
  auto done = [](const D& d, SimSequenceSpec& q, YamlReader&) {
    if (q.world_seed_choice.mode == WorldSeedChoice::Mode::kPerSequence) {
      q.world_seed = sim::sequence_world_seed(d.sim.seed, q.name);
    }
    if (q.world_seed_choice.mode == WorldSeedChoice::Mode::kExplicit) q.world_seed = q.world_seed_choice.value;
  };
  static const FieldTable<D> t{{
      integer<D>(
          "seed", [](auto& d) -> auto& { return d.sim.seed; }, {0, kUnbounded},
          "seed of the sensor's calibration errors and noise (and of the world, by default)"),
      flag<D>(
          "deskew", [](auto& d) -> auto& { return d.sim.deskew; },
          "write points in the frame-time sensor frame (like the KITTI release) instead of raw"),
      nested<D>(
          "sensor", [](auto& d) -> auto& { return d.sim.sensor; }, sensor_table(), "the simulated lidar"),
      nested<D>(
          "biases", [](auto& d) -> auto& { return d.sim.biases; }, biases_table(),
          "the physical error sources, each off by default"),
      nested<D>(
          "world", [](auto& d) -> auto& { return d; }, world,
          "the procedural world around each trajectory (sim::WorldConfig)"),
      list<D>(
          "sequences", &D::sim_sequences, sequence_table(), init, done, [](const SimSequenceSpec& q) { return q.name; },
          "the simulated sequences"),
  }};
  return t;
}

// --- folders of scans and ROS bags (dataset.folder, dataset.rosbag) ---

const FieldTable<io::PointTimeOptions>& point_time_table() {
  using T = io::PointTimeOptions;
  static const FieldTable<T> t{{
      flag<T>("enabled", &T::enabled, "read a per-point time field when the scans have one (false: taken as deskewed)"),
      text<T>("field", &T::field, "the time field; empty = the first of t, time, timestamp, offset_time"),
      choice<T>("unit", &T::unit, kTimeUnits, "auto: told by the span of the first scan's times (one sweep)"),
      choice<T>("reference", &T::reference, kTimeReferences,
                "stamp: seconds from the frame's mid-sweep stamp (debias'); sweep_start: from the first firing "
                "(frames then stamped half a period later); auto: sweep_start when no time is negative"),
  }};
  return t;
}

const FieldTable<FolderSequenceSpec>& folder_sequence_table() {
  using Q = FolderSequenceSpec;
  static const FieldTable<Q> t{{
      text<Q>("name", &Q::name, "the sequence's name in the store and results").in_stage(kSequences).needed(),
      path<Q>("scans", &Q::scans, "folder of .bin, .pcd or .ply scans, one a frame, ordered by name")
          .in_stage(kNoHash)  // enters through the files' identity
          .needed(),
      path<Q>("times", &Q::times, "times file: one time a line (scans in name order) or 'name time' a line")
          .in_stage(kNoHash),
      path<Q>("poses", &Q::poses, "ground truth, KITTI (one pose a scan) or TUM (by time); none = a test sequence")
          .in_stage(kNoHash),
      number<Q>("rate_hz", &Q::rate_hz, {0.0, 1000.0, true}, "frame rate without a times file"),
  }};
  return t;
}

const FieldTable<BagSequenceSpec>& bag_sequence_table() {
  using Q = BagSequenceSpec;
  static const FieldTable<Q> t{{
      text<Q>("name", &Q::name, "the sequence's name in the store and results").in_stage(kSequences).needed(),
      path<Q>("bag", &Q::bag, "ROS 1 bag file").in_stage(kNoHash).needed(),
      text<Q>("topic", &Q::topic, "the sensor_msgs/PointCloud2 topic").needed(),
      path<Q>("poses", &Q::poses, "ground truth file, KITTI (one pose a cloud) or TUM (by time)").in_stage(kNoHash),
      text<Q>("pose_topic", &Q::pose_topic,
              "or ground truth from a geometry_msgs/PoseStamped or nav_msgs/Odometry topic (by time)"),
  }};
  return t;
}

template <class E>
auto sequence_list(std::vector<E> DatasetSpec::*member, const FieldTable<E>& table, const std::string& doc) {
  return list<DatasetSpec>(
      "sequences", member, table, [](const DatasetSpec&, E&) {}, [](const DatasetSpec&, E&, YamlReader&) {},
      [](const E& q) { return q.name; }, doc);
}

const FieldTable<DatasetSpec>& folder_table() {
  static const FieldTable<DatasetSpec> t{
      {sequence_list(&DatasetSpec::folder_sequences, folder_sequence_table(), "one folder of scans a sequence")}};
  return t;
}

const FieldTable<DatasetSpec>& rosbag_table() {
  static const FieldTable<DatasetSpec> t{
      {sequence_list(&DatasetSpec::bag_sequences, bag_sequence_table(), "one bag and topic a sequence")}};
  return t;
}

// --- dataset ---

void check_dataset(YamlReader& r, DatasetSpec& d) {
  if (d.kind == DatasetSpec::Kind::kSim) {
    if (d.sim_sequences.empty()) r.fail(r.node(), "a sim dataset needs sim.sequences");
    return;
  }
  if (d.kind == DatasetSpec::Kind::kFolder || d.kind == DatasetSpec::Kind::kRosbag) {
    const bool folder = d.kind == DatasetSpec::Kind::kFolder;
    const std::string list = folder ? "folder.sequences" : "rosbag.sequences";
    if (!d.sequences.empty() || !d.test_sequences.empty()) {
      r.fail(r.node(), "a " + std::string(folder ? "folder" : "rosbag") + " dataset lists its sequences under " + list +
                           " (name, " + (folder ? "scans" : "bag, topic") + ", ...), not under sequences");
    }
    if (folder ? d.folder_sequences.empty() : d.bag_sequences.empty()) {
      r.fail(r.node(), "a " + std::string(folder ? "folder" : "rosbag") + " dataset needs " + list);
    }
    // Two sequences of one name would share their store files.
    std::vector<std::string> names;
    for (const auto& q : d.folder_sequences) names.push_back(q.name);
    for (const auto& q : d.bag_sequences) names.push_back(q.name);
    for (std::size_t i = 0; i < names.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (names[i] == names[j]) r.fail(r.node(), list + ": the name '" + names[i] + "' is given twice");
    return;
  }
  if (d.root.empty()) r.fail(r.node(), "a kitti dataset needs 'root' (e.g. --set dataset.root=/data/kitti)");
  if (d.sequences.empty() && d.test_sequences.empty()) r.fail(r.node(), "list the sequences to run");
}

const FieldTable<DatasetSpec>& dataset_table() {
  using D = DatasetSpec;
  const auto is_sim = [](const D& d) { return d.kind == D::Kind::kSim; };
  const auto is_folder = [](const D& d) { return d.kind == D::Kind::kFolder; };
  const auto is_rosbag = [](const D& d) { return d.kind == D::Kind::kRosbag; };
  const auto reads_point_times = [](const D& d) { return d.kind == D::Kind::kFolder || d.kind == D::Kind::kRosbag; };
  static const FieldTable<D> t{{
      choice<D>("kind", &D::kind, kKinds,
                "kitti: KITTI-layout data on disk; folder: folders of .bin/.pcd/.ply scans; rosbag: ROS 1 bags; "
                "sim: simulated while running")
          .needed(),
      path<D>("root", &D::root,
              "kitti: root with sequences/NN/{velodyne/, calib.txt, times.txt, optional velodyne_times/ (per-point "
              "times, float32 s from the mid-sweep stamp)} and poses/; folder, rosbag: where relative paths start "
              "(enters through the files read)")
          .in_stage(kNoHash),
      texts<D>("sequences", &D::sequences, "kitti: sequences with ground truth to run").in_stage(kSequences),
      texts<D>("test_sequences", &D::test_sequences, "kitti: sequences without ground truth (train/apply flow)")
          .in_stage(kSequences),
      number<D>("vertical_angle_correction_deg", &D::vertical_angle_correction_deg, {-5.0, 5.0},
                "KISS-ICP's KITTI vertical-angle fix (0.205); 0 = off (the paper's setting)"),
      integer<D>("max_frames", &D::max_frames, {0, kUnbounded},
                 "kitti, folder, rosbag: cap frames per sequence, 0 = all"),
      tr_field(),
      nested<D>("point_time", &D::point_time, point_time_table(), "folder, rosbag: per-point time fields")
          .only_if(reads_point_times, "only allowed with kind: folder or rosbag"),
      nested<D>(
          "folder", [](auto& d) -> auto& { return d; }, folder_table(), "folders of scans (kind: folder)")
          .only_if(is_folder, "only allowed with kind: folder"),
      nested<D>(
          "rosbag", [](auto& d) -> auto& { return d; }, rosbag_table(), "ROS 1 bags (kind: rosbag)")
          .only_if(is_rosbag, "only allowed with kind: rosbag"),
      nested<D>(
          "sim", [](auto& d) -> auto& { return d; }, sim_table(), "the simulator (kind: sim)")
          .only_if(is_sim, "only allowed with kind: sim"),
  }};
  return t;
}

// --- stages ---

const FieldTable<ExtractStage>& extract_table() {
  using E = ExtractStage;
  auto c = [](auto member) {
    return [member](auto& e) -> auto& { return e.config.*member; };
  };
  using X = cloud::ExtractionConfig;
  static const FieldTable<E> t{{
      integer<E>("k", c(&X::k), {4, 64}, "neighbours per point, the query included"),
      threshold<&X::eps_intensity, &E::auto_intensity>("eps_intensity", 0.0,
                                                       "eps_I on I r^2 (m^2), or auto: chosen per sequence"),
      threshold<&X::eps_planarity, &E::auto_planarity>("eps_planarity", 1.0,
                                                       "eps_p on (l1 + l2 + l3) / l1, or auto: chosen per sequence"),
      number<E>("target_fraction", &E::target_fraction, {0.0, 1.0, true}, "auto thresholds: kept fraction (paper 5 %)"),
      number<E>("intensity_share", &E::intensity_share, {0.0, 1.0}, "auto thresholds: share of the intensity rule"),
      integer<E>("sample_frames", &E::sample_frames, {1, 1000}, "frames sampled per sequence for auto thresholds"),
      integer<E>("batch_frames", &E::batch_frames, {1, 100000}, "frames processed in parallel between store writes"),
      choice<E>("neighbour_search", c(&X::search), kSearches, "range_image (fast) or kdtree (exact k-NN)"),
      integer<E>("ring_window", c(&X::ring_window), {0, 16}, "range image: rings searched above and below"),
      integer<E>("column_window", c(&X::column_window), {1, 100}, "range image: columns searched either side"),
      integer<E>("min_rings", c(&X::min_rings), {1, 33}, "range image: fewer rings in a neighbourhood, no geometry"),
      number<E>("max_neighbour_distance", c(&X::max_neighbour_distance), {0.0, 100.0, true},
                "farther returns are not neighbours [m]"),
      integer<E>(
          "range_image_columns", [](auto& e) -> auto& { return e.config.image.columns; }, {64, 65535},
          "azimuth bins over 360 degrees"),
      integer<E>(
          "range_image_min_rings", [](auto& e) -> auto& { return e.config.image.min_rings; }, {1, 65535},
          "ring detection from scan order is trusted from this many rings"),
      integer<E>(
          "range_image_max_rings", [](auto& e) -> auto& { return e.config.image.max_rings; }, {1, 65535},
          "... up to this many"),
      integer<E>(
          "range_image_fallback_rows", [](auto& e) -> auto& { return e.config.image.fallback_rows; }, {1, 65535},
          "rows when the scan is not stored ring by ring"),
      number<E>(
          "range_image_min_range", [](auto& e) -> auto& { return e.config.image.min_range; }, {0.0, 100.0},
          "closer points are invalid (no geometry, no ground) [m]"),
      number<E>(
          "ground_sensor_height", [](auto& e) -> auto& { return e.config.ground.sensor_height; }, {0.0, 10.0},
          "ground detection: sensor above the ground [m]"),
      number<E>(
          "ground_max_slope_deg", [](auto& e) -> auto& { return e.config.ground.max_slope_deg; }, {0.0, 89.0},
          "ground detection: steepest slope between ground returns"),
      number<E>(
          "ground_step_tolerance", [](auto& e) -> auto& { return e.config.ground.step_tolerance; }, {0.0, 10.0},
          "ground detection: height noise allowed on the slope [m]"),
      integer<E>(
          "ground_keypoints", [](auto& e) -> auto& { return e.config.ground_samples.count; }, {0, 1000000},
          "ground points added per frame for the odometry, spread evenly in x-y (beyond the paper; 0 = the "
          "paper's keypoints only)"),
      number<E>(
          "ground_keypoints_range", [](auto& e) -> auto& { return e.config.ground_samples.max_range; },
          {0.0, 1000.0, true}, "ground samples within this x-y distance [m]"),
      number<E>(
          "ground_keypoints_neighbour_distance",
          [](auto& e) -> auto& { return e.config.ground_samples.max_neighbour_distance; }, {0.0, 100.0, true},
          "neighbour distance for the ground samples' normals [m]"),
  }};
  return t;
}

const FieldTable<odometry::OdometryConfig>& odometry_table() {
  using O = odometry::OdometryConfig;
  static const FieldTable<O> t{{
      number<O>("voxel_size", &O::voxel_size, {0.01, 100.0}, "edge of a local-map voxel [m]"),
      integer<O>("max_points_per_voxel", &O::max_points_per_voxel, {1, 10000}, "points kept per voxel"),
      number<O>("min_point_distance", &O::min_point_distance, {0.0, 100.0},
                "a new map point this close to one in its voxel is skipped [m]"),
      number<O>("max_range", &O::max_range, {1.0, 1000.0}, "keypoints beyond are ignored, map voxels dropped [m]"),
      number<O>("min_range", &O::min_range, {0.0, 100.0}, "keypoints closer (the ego vehicle) are ignored [m]"),
      number<O>("initial_threshold", &O::initial_threshold, {0.0, 100.0, true},
                "adaptive gate's sigma before any motion is seen [m]"),
      number<O>("min_motion", &O::min_motion, {0.0, 100.0}, "smaller model errors do not update the gate [m]"),
      number<O>("gate_sigmas", &O::gate_sigmas, {0.0, 100.0, true}, "correspondence distance = this * sigma"),
      number<O>("fixed_gate", &O::fixed_gate, {0.0, 100.0}, "> 0 replaces the adaptive gate [m]"),
      choice<O>("normal_source", &O::normal_source, kNormals,
                "keypoint (the paper) or map: the matched map point's (the keypoint's where it has none)"),
      number<O>("plane_sigma", &O::plane_sigma, {0.0, 100.0, true}, "point-to-plane whitening [m]"),
      number<O>("point_sigma", &O::point_sigma, {0.0, 100.0, true}, "point-to-point whitening [m]"),
      number<O>("elevation_weight_range", &O::elevation_weight_range, {0.0, 1e6},
                "> 0: point-to-plane sigma grows with the lever of a laser elevation error [m]; 0 = off"),
      number<O>("gm_scale", &O::gm_scale, {-1.0, 1e6}, "Geman-McClure scale; <= 0 = adaptive"),
      flag<O>("use_nonplanar", &O::use_nonplanar, "point-to-point terms for the non-planar keypoints"),
      integer<O>("min_planar_keypoints", &O::min_planar_keypoints, {0, kUnbounded},
                 "fewer planar keypoints: point-to-point terms too"),
      number<O>("qc_translation", &O::qc_translation, {0.0, 1e9, true}, "motion prior PSD, translation"),
      number<O>("qc_rotation", &O::qc_rotation, {0.0, 1e9, true}, "motion prior PSD, rotation"),
      number<O>("initial_velocity_sigma", &O::initial_velocity_sigma, {0.0, 1e9, true},
                "prior sigma on the first frame's velocity"),
      numbers<O>("initial_speeds", &O::initial_speeds, {-100.0, 100.0}, 0,
                 "forward speeds (m/s) also tried as frame 1's initial guess (none: from rest)"),
      flag<O>("use_motion_prior", &O::use_motion_prior, "constant-velocity (white-noise-on-acceleration) prior"),
      flag<O>("continuous_time", &O::continuous_time, "per-point poses from the point times"),
      flag<O>("velocity_from_scan", &O::velocity_from_scan,
              "the points' deskew informs the velocity (else only the motion prior does)"),
      number<O>("velocity_step_cost_ratio", &O::velocity_step_cost_ratio, {0.0, 1e9},
                "cost per match over the recent median above which a frame's scan informs its velocity; 0 = never"),
      choice<O>("solver", &O::solver, kSolvers, "gauss_newton (fast) or ceres (same cost)"),
      integer<O>("max_iterations", &O::max_iterations, {1, 10000}, "outer iterations, each re-matches"),
      integer<O>("first_frame_iterations", &O::first_frame_iterations, {1, 10000}, "while the velocity is unknown"),
      number<O>("first_frame_refine", &O::first_frame_refine, {0.0, 1.0}, "frame 1 solved again at this gate; 0 = off"),
      number<O>("convergence_translation", &O::convergence_translation, {0.0, 1.0, true}, "stop below this step [m]"),
      number<O>("convergence_rotation", &O::convergence_rotation, {0.0, 1.0, true}, "... and this rotation [rad]"),
      number<O>("rematch_translation", &O::rematch_translation, {0.0, 1.0},
                "below this step keep the matches [m]; 0 = re-match always"),
      number<O>("rematch_rotation", &O::rematch_rotation, {0.0, 1.0}, "... and this rotation [rad]"),
      integer<O>("ceres_inner_iterations", &O::ceres_inner_iterations, {1, 1000}, "LM iterations per outer one"),
      integer<O>("min_matches", &O::min_matches, {0, kUnbounded}, "fewer matches: the motion prior alone"),
      number<O>("degeneracy_eigenvalue", &O::degeneracy_eigenvalue, {0.0, 1e12}, "smallest information eigenvalue"),
      number<O>("degeneracy_ratio", &O::degeneracy_ratio, {0.0, 1.0}, "relative degeneracy below this warns"),
      number<O>("basin_retry_ratio", &O::basin_retry_ratio, {0.0, 1.0},
                "inlier fraction under this x the recent median: solve again from the wide gate; 0 = off"),
      integer<O>("basin_retry_window", &O::basin_retry_window, {1, 100000}, "frames in that recent median"),
      flag<O>("laser_calibration", &O::laser_calibration,
              "learn each laser's elevation and range error from the residuals and correct later frames (needs "
              "scans stored ring by ring)"),
      integer<O>("laser_calibration_start", &O::laser_calibration_start, {0, kUnbounded},
                 "frames learned from before the first correction"),
      number<O>("laser_calibration_noise", &O::laser_calibration_noise, {0.0, 10.0, true},
                "sigma of one residual in the self-calibration [m]"),
      number<O>("laser_calibration_elevation_sigma", &O::laser_calibration_elevation_sigma, {0.0, 1.0, true},
                "prior sigma of a laser's elevation error [rad]"),
      number<O>("laser_calibration_range_sigma", &O::laser_calibration_range_sigma, {0.0, 10.0, true},
                "prior sigma of a laser's range error [m]"),
      flag<O>("laser_calibration_centered", &O::laser_calibration_centered,
              "remove the lasers' mean elevation error from the self-calibration (the pose's share)"),
      number<O>("laser_calibration_min_range", &O::laser_calibration_min_range, {0.0, 1000.0},
                "keypoints nearer than this teach the self-calibration nothing [m]; 0 = all"),
      integer<O>("block_size", &O::block_size, {1, 1 << 20}, "points per parallel block (fixes the sum order)"),
  }};
  return t;
}

const FieldTable<gp::GpConfig>& gp_table() {
  using G = gp::GpConfig;
  static const FieldTable<G> t{{
      choice<G>("method", &G::method, kMethods, "exact, subset (of data, as fitrgp) or vfe (sparse)"),
      integer<G>("inducing_points", &G::inducing_points, {1, 100000}, "vfe: inducing inputs"),
      integer<G>("subset_size", &G::subset_size, {2, 100000}, "subset: points for the hyperparameters"),
      choice<G>("subset_predict", &G::subset_predict, kSubsetPredicts, "subset: predict from the subset or VFE"),
      integer<G>("hyper_subset", &G::hyper_subset, {0, 10000000}, "vfe: hyperparameters on this many points; 0 = all"),
      integer<G>("vfe_init_subset", &G::vfe_init_subset, {0, 100000},
                 "vfe: restarts search the exact LML on this many points (0 = on the bound itself)"),
      integer<G>("restarts", &G::restarts, {1, 1000}, "starts of the hyperparameter search"),
      integer<G>("max_iterations", &G::max_iterations, {1, 100000}, "LBFGS iterations per start"),
      integer<G>("seed", &G::seed, {0, kUnbounded}, "subset, inducing-point and restart seed"),
      flag<G>("standardize", &G::standardize, "standardize inputs and targets"),
      number<G>("noise_floor", &G::noise_floor, {0.0, 0.99}, "noise lower bound as a fraction of std(y)"),
      number<G>("length_prior_sd", &G::length_prior_sd, {0.0, 100.0}, "log-normal length-scale prior; 0 = off"),
      flag<G>("parallel_restarts", &G::parallel_restarts, "restarts as parallel tasks (same answer)").in_stage(kNoHash),
  }};
  return t;
}

Field<CvStage> dofs_field() {
  const json type = {{"type", "array"}, {"items", {{"enum", dof_names().all()}}}};
  return leaf<CvStage>(
      "dofs", &CvStage::dofs, type, "degrees of freedom corrected",
      [](YamlReader& r, const std::string& k, std::vector<Dof>& out) {
        std::vector<std::string> names;
        r.optional_strings(k, names);
        if (names.empty()) return;
        out.clear();
        for (const auto& s : names) {
          try {
            out.push_back(dof_from_string(s));
          } catch (const InputError& e) {
            r.fail(r.node()[k], k, e.what());
          }
        }
      },
      [](const std::vector<Dof>& v) {
        json out = json::array();
        for (Dof d : v) out.push_back(to_string(d));
        return out;
      });
}

/// features.<dof>: a feature spec per DOF; a corrected DOF without one gets normals3.
Field<CvStage> features_field() {
  static const FieldTable<CvStage> per_dof = [] {
    FieldTable<CvStage> t;
    for (const auto& [dof, spellings] : dof_names().spellings) {
      const Dof d = dof;
      t.fields.push_back(leaf<CvStage>(
          spellings.front(), [](auto& c) -> auto& { return c; }, json{{"type", "string"}},
          "feature set of " + spellings.front(),
          [d](YamlReader& r, const std::string& k, CvStage& c) {
            std::string f;
            r.optional_string(k, f);
            if (f.empty()) return;
            try {
              feature_parts(f);
            } catch (const InputError& e) {
              r.fail(r.node()[k], k, e.what());
            }
            c.features[d] = f;
          },
          [d](const CvStage& c) { return c.features.count(d) ? json(c.features.at(d)) : json(); }));
    }
    return t;
  }();
  return nested<CvStage>(
      "features", [](auto& c) -> auto& { return c; }, per_dof,
      "feature set per DOF: a registry name, velocity6 (the odometry's body velocity), or several joined with + "
      "(normals3+velocity6); a corrected DOF without one gets normals3",
      [](YamlReader&, CvStage& c) {
        for (Dof d : c.dofs)
          if (!c.features.count(d)) c.features[d] = "normals3";
      });
}

const FieldTable<CvStage>& cv_table() {
  using C = CvStage;
  static const FieldTable<C> t{{
      dofs_field(),
      features_field().in_stage("cv_fit"),
      nested<C>("gp", &C::gp, gp_table(), "the GP fit per fold and DOF").in_stage("cv_fit"),
      choice<C>("inputs", &C::inputs, input_window_names(),
                "window: each window error regressed on its features averaged over the kappa frames; frame: on "
                "frame tau's alone (the paper)")
          .in_stage("cv_fit"),
      integer<C>("input_smoothing", &C::input_smoothing, {0, 100000},
                 "per-frame inputs replaced by their centred moving average over this many frames (0 = off)")
          .in_stage("cv_fit"),
      integer<C>("slow_inputs", &C::slow_inputs, {0, 100000},
                 "inputs followed by their average over this many frames around the window (0 = off)")
          .in_stage("cv_fit"),
      number<C>("target_clip", &C::target_clip, {0.0, 1e6},
                "training errors clipped to median +- c * 1.4826 MAD per DOF (0 = off, the paper)")
          .in_stage("cv_fit"),
      number<C>("variance_gate", &C::variance_gate, {0.0, 1e6},
                "each predicted row m shrunk to m * m^2 / (m^2 + gate * var) (0 = off, the paper)"),
      choice<C>("constant", &C::constant, constant_model_names(),
                "the constant candidate: per_metre (the training errors' rate per metre times the window's length) "
                "or per_window (the training windows' mean)"),
      choice<C>("selection", &C::select_by_inner_cv, kSelections,
                "inner_cv: the GP only where CV on the training sequences shows it helps; always_gp: the paper"),
      number<C>("selection_min_t", &C::selection_min_t, {0.0, 1e6}, "paired t a correction needs over none"),
      number<C>("selection_max_harm", &C::selection_max_harm, {0.0, 1e6},
                "no inner held-out sequence's drift may grow by more than this fraction"),
      number<C>("selection_harm_level", &C::selection_harm_level, {0.5, 0.999},
                "level of the held-out sequence's predictive bound on its drift change"),
      numbers<C>("selection_scales", &C::selection_scales, {0.0, 2.0}, 1, "factors each candidate is tried at"),
      integer<C>("selection_min_sequences", &C::selection_min_sequences, {2, 100000},
                 "with fewer training sequences a DOF is left uncorrected"),
      number<C>("selection_min_step", &C::selection_min_step, {0.0, 1.0},
                "mean relative change of the inner drift a step of the selection must make (its test)"),
      number<C>("selection_effect_limit", &C::selection_effect_limit, {0.0, 1e6},
                "a correction is scaled back to this times the largest effect the inner CV validated (0 = off)"),
      flag<C>("selection_gated", &C::selection_gated,
              "the inner CV scores its candidates after the variance gate, as they are applied"),
  }};
  return t;
}

const FieldTable<CalibrateStage>& calibrate_table() {
  using C = CalibrateStage;
  static const FieldTable<C> t{{
      flag<C>("enabled", &C::enabled,
              "learn the per-laser errors on the training drives at their truth and rerun each held-out drive with "
              "them"),
      number<C>("gate", &C::gate, {0.0, 10.0, true}, "match distance at a ground-truth pose [m]"),
      integer<C>("passes", &C::passes, {1, 10}, "passes over each drive at its truth, each corrected by the last"),
      number<C>("min_range", &C::min_range, {0.0, 1000.0}, "keypoints nearer than this teach no laser [m]; 0 = all"),
      number<C>("plane_radius", &C::plane_radius, {0.0, 10.0},
                "compare keypoints with the plane the map's points within this radius fit [m]; 0 = their own normal"),
      number<C>("max_harm", &C::max_harm, {0.0, 1e6}, "no training drive's drift may grow by more than this fraction")
          .in_stage("correct"),
      number<C>("min_t", &C::min_t, {0.0, 1e6}, "paired t of the training drives' mean relative drift gain")
          .in_stage("correct"),
      number<C>("harm_level", &C::harm_level, {0.5, 0.999},
                "level of the predictive bound on a new drive's drift change (within max_harm)")
          .in_stage("correct"),
      integer<C>("min_sequences", &C::min_sequences, {3, 100000},
                 "training sequences needed, the held-out one included")
          .in_stage("correct"),
      flag<C>("compare_with_gp", &C::compare_with_gp,
              "apply the calibration only where its inner gain beats the GP correction's (false: wherever accepted)")
          .in_stage("correct"),
      number<C>("scale", &C::scale, {0.0, 1.0, true}, "fraction of the calibrated odometry's change that is applied")
          .in_stage("correct"),
      flag<C>("constant", &C::constant,
              "weigh the calibrated odometry corrected by the training drives' remaining error per metre too")
          .in_stage("correct"),
      flag<C>("constant_shrink", &C::constant_shrink,
              "that error per metre: the median drive's, shrunk by the drives' disagreement (false: pooled)")
          .in_stage("correct"),
      number<C>("constant_domain_ratio", &C::constant_domain_ratio, {0.0, 1e6},
                "learn that constant on the training drives climbing within this factor of the drive (0: all)")
          .in_stage("correct"),
  }};
  return t;
}

const FieldTable<MapStage>& map_table() {
  using M = MapStage;
  static const FieldTable<M> t{{
      number<M>("resolution", &M::resolution, {0.01, 10.0}, "OctoMap voxel size [m]"),
      number<M>("max_range", &M::max_range, {1.0, 1000.0}, "points farther are not inserted [m]"),
      integer<M>("every_kth_frame", &M::every_kth_frame, {1, kUnbounded}, "frames inserted"),
      flag<M>("keypoints_only", &M::keypoints_only, "insert the keypoints instead of the whole scans"),
  }};
  return t;
}

const FieldTable<UnitResources>& unit_resources_table() {
  using U = UnitResources;
  static const FieldTable<U> t{{
      integer<U>("cpus", &U::cpus, {1, 1024}, "cores (sbatch --cpus-per-task; also the unit's thread count)"),
      integer<U>("memory_mb", &U::memory_mb, {16, 16777216}, "memory [MiB] (sbatch --mem)"),
      integer<U>("time_minutes", &U::time_minutes, {1, 525600}, "time limit [min] (sbatch --time)"),
  }};
  return t;
}

const FieldTable<ClusterSpec>& cluster_table() {
  using C = ClusterSpec;
  static const FieldTable<C> t{{
      nested<C>("sequence", &C::sequence, unit_resources_table(), "one sequence's extract, odometry and errors"),
      nested<C>("fold", &C::fold, unit_resources_table(), "one cv fold: all DOF of one held-out sequence"),
      nested<C>("finish", &C::finish, unit_resources_table(),
                "cv merge, correct, train, apply, report, diagnose (and map)"),
      flag<C>("map", &C::map, "the finish unit also builds the OctoMaps (debias map)"),
  }};
  return t;
}

const FieldTable<Job>& stages_table() {
  static const FieldTable<Job> errors{{
      integer<Job>("kappa", &Job::kappa, {1, 1000}, "window of the odometry errors (paper: 2..20)"),
  }};
  static const FieldTable<Job> t{{
      nested<Job>("extract", &Job::extract, extract_table(), "keypoints and features per frame").in_stage("extract"),
      nested<Job>("odometry", &Job::odometry, odometry_table(), "the lidar odometry").in_stage("odometry"),
      nested<Job>(
          "errors", [](auto& j) -> auto& { return j; }, errors, "kappa-window errors")
          .in_stage("errors"),
      nested<Job>("cv", &Job::cv, cv_table(), "the GP cross-validation").in_stage("cv"),
      nested<Job>("calibrate", &Job::calibrate, calibrate_table(), "per-laser calibration from the training drives")
          .in_stage("calibrate"),
      nested<Job>("map", &Job::map, map_table(), "OctoMaps before and after").in_stage("map"),
  }};
  return t;
}

}  // namespace

const Names<InputWindow>& input_window_names() {
  static const Names<InputWindow> n{{{InputWindow::kFrame, {"frame"}}, {InputWindow::kKappa, {"window"}}}};
  return n;
}

const Names<ConstantModel>& constant_model_names() {
  static const Names<ConstantModel> n{
      {{ConstantModel::kPerWindow, {"per_window"}}, {ConstantModel::kPerMetre, {"per_metre", "per_meter"}}}};
  return n;
}

ConstantModel constant_model_from_string(const std::string& s) {
  return constant_model_names().parse(s, "cv constant");
}
std::string to_string(ConstantModel m) { return constant_model_names().to(m); }

std::string to_string(DatasetSpec::Kind kind) { return kKinds.to(kind); }

InputWindow input_window_from_string(const std::string& s) { return input_window_names().parse(s, "cv inputs"); }
std::string to_string(InputWindow w) { return input_window_names().to(w); }

const FieldTable<Job>& job_table() {
  static const FieldTable<Job> t{{
      text<Job>("name", &Job::name, "job name (default: the file name)").in_stage(kNoHash),
      path<Job>("output", &Job::output, "output directory (default results/<name>)").in_stage(kNoHash),
      integer<Job>("threads", &Job::threads, {0, 1024}, "worker threads, 0 = all cores; results do not depend on it")
          .in_stage(kNoHash),
      integer<Job>("kappa", &Job::kappa, {1, 1000}, "window of the odometry errors (also stages.errors.kappa)")
          .in_stage("errors"),
      nested<Job>("dataset", &Job::dataset, dataset_table(), "what to run on", check_dataset)
          .in_stage("extract")
          .needed(),
      nested<Job>(
          "stages", [](auto& j) -> auto& { return j; }, stages_table(), "each stage's settings"),
      nested<Job>("cluster", &Job::cluster, cluster_table(),
                  "resources of the work units `debias submit` gives a scheduler (results do not depend on it)")
          .in_stage(kNoHash),
  }};
  return t;
}

}  // namespace debias::pipeline
