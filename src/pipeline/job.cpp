#include "debias/pipeline/job.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "debias/version.hpp"
#include "inputs.hpp"
#include "yaml_reader.hpp"

namespace debias::pipeline {
namespace {

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string dump(const YAML::Node& n) {
  if (!n) return "~";
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

// "jobs/x.yaml (with --set a=1, --set b=2)": settings checked after reading may come from either.
std::string with_overrides(const std::string& file, const std::vector<std::string>& overrides) {
  std::string out = file;
  for (std::size_t i = 0; i < overrides.size(); ++i) out += (i == 0 ? " (with --set " : ", --set ") + overrides[i];
  return overrides.empty() ? out : out + ")";
}

/// Applies `--set key.path=value` and returns the key path.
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
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    }
    if (!next.IsMap()) throw InputError("--set '" + text + "': '" + parts[i] + "' is not a mapping");
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
  return key;
}

geometry::Mat4 read_Tr(YamlReader& r, const std::string& key) {
  const auto n = r.node()[key];
  r.mark_seen(key);
  if (!n.IsSequence() || (n.size() != 12 && n.size() != 16)) r.fail(n, key, "expected 12 numbers (3x4 row-major)");
  geometry::Mat4 T = geometry::Mat4::Identity();
  for (std::size_t i = 0; i < 12; ++i) {
    double v = 0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
      r.fail(n, key, "expected 12 finite numbers (3x4 row-major)");
    }
    T(static_cast<int>(i / 4), static_cast<int>(i % 4)) = v;
  }
  const double det = T.topLeftCorner<3, 3>().determinant();
  if (!(std::abs(det) > 1e-6)) r.fail(n, key, "Tr is singular (det of its 3x3 part = " + std::to_string(det) + ")");
  return T;
}

// The world seed as written: `shared` (the sim seed), `per_sequence` (mixed with the sequence
// name) or a number.
struct WorldSeedChoice {
  enum class Mode { kShared, kPerSequence, kExplicit } mode = Mode::kShared;
  std::uint64_t value = 0;
};

void read_world(YamlReader wr, sim::WorldConfig& w, WorldSeedChoice& seed) {
  std::string scene = sim::to_string(w.scene);
  wr.optional_string("scene", scene, {"street", "tunnel", "open_field", "highway"});
  w.scene = sim::parse_scene(scene);
  wr.optional_double("density", w.density, 0.0, 10.0);
  wr.optional_double("road_half_width", w.road_half_width, 1.0, 50.0);
  wr.optional_double("district_size", w.district_size, 10.0, 10000.0);
  wr.optional_double("tunnel_height", w.tunnel_height, 3.0, 50.0);
  wr.optional_double("tunnel_walkway", w.tunnel_walkway, 0.0, 10.0);
  if (wr.has("seed")) {
    const auto n = wr.node()["seed"];
    const std::string v = n.IsScalar() ? n.as<std::string>() : std::string();
    long long number = 0;
    wr.mark_seen("seed");
    if (v == "shared") {
      seed.mode = WorldSeedChoice::Mode::kShared;
    } else if (v == "per_sequence") {
      seed.mode = WorldSeedChoice::Mode::kPerSequence;
    } else if (n.IsScalar() && YAML::convert<long long>::decode(n, number) && number >= 0) {
      seed = {WorldSeedChoice::Mode::kExplicit, static_cast<std::uint64_t>(number)};
    } else {
      wr.fail(n, "seed", "expected shared, per_sequence or a non-negative integer, got '" + v + "'");
    }
  }
  wr.finish();
}

void read_sim(YamlReader r, DatasetSpec& d) {
  auto& s = d.sim;
  r.optional_int("seed", s.seed, 0);
  r.optional_bool("deskew", s.deskew);
  {
    auto sr = r.child("sensor");
    std::string model = sim::to_string(s.sensor.model);
    sr.optional_string("model", model, {"hdl64", "hdl32", "vlp16"});
    s.sensor.model = sim::parse_sensor_model(model);
    sr.optional_int("azimuth_steps", s.sensor.azimuth_steps, 0, 100000);
    sr.optional_double("rate_hz", s.sensor.rate_hz, 0.0, 100.0, true);
    sr.optional_double("min_range", s.sensor.min_range, 0.0, 100.0);
    sr.optional_double("max_range", s.sensor.max_range, 1.0, 1000.0);
    sr.optional_double("range_noise_sigma", s.sensor.range_noise_sigma, 0.0, 1.0);
    sr.optional_double("dropout_probability", s.sensor.dropout_probability, 0.0, 1.0);
    sr.finish();
  }
  {
    auto br = r.child("biases");
    std::string preset;
    br.optional_string("preset", preset, {"all", "none"});
    if (preset == "all") s.biases = sim::BiasConfig::all();
    if (preset == "none") s.biases = sim::BiasConfig::none();
    auto c = br.child("calibration");
    c.optional_bool("enabled", s.biases.calibration.enabled);
    c.optional_double("elevation_sigma_deg", s.biases.calibration.elevation_sigma_deg, 0.0, 5.0);
    c.optional_double("range_sigma", s.biases.calibration.range_sigma, 0.0, 1.0);
    c.optional_double("azimuth_sigma_deg", s.biases.calibration.azimuth_sigma_deg, 0.0, 5.0);
    c.finish();
    auto f = br.child("footprint");
    f.optional_bool("enabled", s.biases.footprint.enabled);
    f.optional_double("divergence_mrad", s.biases.footprint.divergence_mrad, 0.0, 100.0);
    f.optional_int("rings", s.biases.footprint.rings, 0, 8);
    f.optional_int("rays_per_ring", s.biases.footprint.rays_per_ring, 1, 64);
    std::string combine;
    f.optional_string("combine", combine, {"mean", "first", "strongest"});
    if (!combine.empty()) s.biases.footprint.combine = sim::parse_footprint_combine(combine);
    f.finish();
    auto w = br.child("range_walk");
    w.optional_bool("enabled", s.biases.range_walk.enabled);
    w.optional_double("walk_m", s.biases.range_walk.walk_m, 0.0, 1.0);
    w.optional_double("exponent", s.biases.range_walk.exponent, 0.0, 10.0);
    w.finish();
    auto m = br.child("motion_distortion");
    m.optional_bool("enabled", s.biases.motion.enabled);
    m.finish();
    br.finish();
  }
  WorldSeedChoice world_seed;
  read_world(r.child("world"), s.world, world_seed);
  if (r.has("sequences")) {
    r.mark_seen("sequences");
    const auto seqs = r.node()["sequences"];
    if (!seqs.IsSequence()) r.fail(seqs, "sequences", "expected a list of sequences");
    for (std::size_t i = 0; i < seqs.size(); ++i) {
      SimSequenceSpec spec;
      YamlReader rr = r.at(seqs[i], r.key_path("sequences") + "[" + std::to_string(i) + "]");
      rr.optional_string("name", spec.name);
      if (spec.name.empty()) r.fail(seqs[i], "sequences", "every simulated sequence needs a name");
      std::string poses, calib;
      rr.optional_string("poses", poses);
      rr.optional_string("calib", calib);
      if (!poses.empty()) spec.poses = fs::path(poses);
      if (!calib.empty()) spec.calib = fs::path(calib);
      auto pr = rr.child("path");
      std::string kind = "straight";
      pr.optional_string("kind", kind, {"straight", "loop", "hills", "stop_and_go"});
      spec.path.kind = sim::parse_path_kind(kind);
      pr.optional_double("length", spec.path.length, 1.0, 1e6);
      pr.optional_double("speed", spec.path.speed, 0.0, 100.0);
      pr.optional_double("hill_amplitude", spec.path.hill_amplitude, 0.0, 100.0);
      pr.optional_double("hill_wavelength", spec.path.hill_wavelength, 1.0, 1e5);
      pr.optional_double("stop_seconds", spec.path.stop_seconds, 0.0, 600.0);
      pr.finish();
      rr.optional_int("max_frames", spec.max_frames, 0);
      rr.optional_bool("ground_truth", spec.ground_truth);
      spec.world = s.world;
      WorldSeedChoice seed = world_seed;
      read_world(rr.child("world"), spec.world, seed);
      if (seed.mode == WorldSeedChoice::Mode::kPerSequence)
        spec.world_seed = sim::sequence_world_seed(s.seed, spec.name);
      if (seed.mode == WorldSeedChoice::Mode::kExplicit) spec.world_seed = seed.value;
      rr.finish();
      d.sim_sequences.push_back(spec);
    }
  }
  r.finish();
}

}  // namespace

Dof dof_from_string(const std::string& s) {
  static const std::map<std::string, Dof> names = {{"x", Dof::kX},       {"y", Dof::kY},         {"z", Dof::kZ},
                                                   {"roll", Dof::kRoll}, {"pitch", Dof::kPitch}, {"yaw", Dof::kYaw}};
  const auto it = names.find(s);
  if (it == names.end()) throw InputError("unknown degree of freedom '" + s + "' (x, y, z, roll, pitch, yaw)");
  return it->second;
}

std::string to_string(Dof d) {
  static const char* names[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  return names[static_cast<int>(d)];
}

namespace {

std::string dofs_and_features(const CvStage& cv) {
  std::string out;
  for (Dof d : cv.dofs) out += to_string(d) + "=" + cv.features.at(d) + ",";
  return out;
}

std::string scales_fingerprint(const std::vector<double>& scales) {
  std::string out;
  for (double v : scales) out += std::to_string(v) + ",";
  return out;
}

/// Every GP setting, so that a changed default in code recomputes the cv stage.
std::string gp_fingerprint(const gp::GpConfig& g) {
  std::ostringstream s;
  s << gp::to_string(g.method) << '|' << g.inducing_points << '|' << g.subset_size << '|'
    << static_cast<int>(g.subset_predict) << '|' << g.hyper_subset << '|' << g.vfe_init_subset << '|' << g.restarts
    << '|' << g.max_iterations << '|' << g.seed << '|' << g.standardize << '|' << g.noise_floor << '|'
    << g.length_prior_sd;
  return s.str();
}

}  // namespace

InputWindow input_window_from_string(const std::string& s) {
  if (s == "frame") return InputWindow::kFrame;
  if (s == "window") return InputWindow::kKappa;
  throw InputError("unknown cv inputs '" + s + "' (frame, window)");
}

std::string to_string(InputWindow w) { return w == InputWindow::kFrame ? "frame" : "window"; }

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

Job read_job(const fs::path& path, const std::vector<std::string>& overrides) {
  YAML::Node root;
  const std::string file = path.string();
  if (!fs::exists(path)) throw InputError("job file '" + file + "' does not exist");
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw InputError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file + ": a job file must be a YAML mapping");
  auto applied = std::make_shared<Overrides>();
  for (const auto& o : overrides) applied->emplace_back(apply_override(root, o), o);

  Job job;
  job.source = path;
  YamlReader top(root, "", file, applied);
  top.optional_string("name", job.name);
  if (job.name.empty()) job.name = path.stem().string();
  std::string output;
  top.optional_string("output", output);
  job.output = output.empty() ? fs::path("results") / job.name : fs::path(output);
  top.optional_int("threads", job.threads, 0, 1024);
  top.optional_int("kappa", job.kappa, 1, 1000);  // also accepted under stages.errors

  // --- dataset ---
  {
    auto dr = top.child("dataset");
    if (!top.has("dataset")) throw InputError(file + ": 'dataset' is required");
    auto& d = job.dataset;
    std::string kind;
    dr.optional_string("kind", kind, {"kitti", "sim"});
    if (kind.empty()) dr.fail(dr.node(), "'kind' is required (kitti or sim)");
    d.kind = kind == "kitti" ? DatasetSpec::Kind::kKitti : DatasetSpec::Kind::kSim;
    std::string root_dir;
    dr.optional_string("root", root_dir);
    d.root = root_dir;
    dr.optional_strings("sequences", d.sequences);
    dr.optional_strings("test_sequences", d.test_sequences);
    dr.optional_double("vertical_angle_correction_deg", d.vertical_angle_correction_deg, -5.0, 5.0);
    dr.optional_int("max_frames", d.max_frames, 0);
    if (dr.has("Tr")) d.Tr = read_Tr(dr, "Tr");
    auto sr = dr.child("sim");
    if (d.kind == DatasetSpec::Kind::kSim) {
      read_sim(sr, d);
      if (d.sim_sequences.empty()) dr.fail(dr.node(), "a sim dataset needs sim.sequences");
    } else {
      if (sr.node() && !sr.node().IsNull()) sr.fail(sr.node(), "only allowed with kind: sim");
      if (d.root.empty()) dr.fail(dr.node(), "a kitti dataset needs 'root' (e.g. --set dataset.root=/data/kitti)");
      if (d.sequences.empty() && d.test_sequences.empty()) dr.fail(dr.node(), "list the sequences to run");
    }
    dr.finish();
  }

  // --- stages ---
  auto stages = top.child("stages");
  {
    auto er = stages.child("extract");
    auto& e = job.extract;
    er.optional_int("k", e.config.k, 4, 64);
    e.auto_intensity = er.optional_double_or_auto("eps_intensity", e.config.eps_intensity, 0.0, 1e12, e.auto_intensity);
    e.auto_planarity = er.optional_double_or_auto("eps_planarity", e.config.eps_planarity, 1.0, 1e12, e.auto_planarity);
    er.optional_double("target_fraction", e.target_fraction, 0.0, 1.0, true);
    er.optional_double("intensity_share", e.intensity_share, 0.0, 1.0);
    er.optional_int("sample_frames", e.sample_frames, 1, 1000);
    er.optional_int("batch_frames", e.batch_frames, 1, 100000);
    er.optional_int("range_image_columns", e.config.image.columns, 64, 65535);
    er.optional_int("column_window", e.config.column_window, 1, 100);
    // Beyond the paper, on by default: ground samples for the odometry's z, roll and pitch
    // (cloud::GroundSampleConfig; biased sim-kitti-short 0.70 -> 0.45 %). 0 = the paper's keypoints.
    e.config.ground_samples.count = kDefaultGroundKeypoints;
    er.optional_int("ground_keypoints", e.config.ground_samples.count, 0, 1000000);
    std::string search = "range_image";
    er.optional_string("neighbour_search", search, {"range_image", "kdtree"});
    e.config.search = search == "kdtree" ? cloud::NeighbourSearch::kKdTree : cloud::NeighbourSearch::kRangeImage;
    er.finish();
  }
  {
    auto orr = stages.child("odometry");
    auto& o = job.odometry;
    orr.optional_double("voxel_size", o.voxel_size, 0.01, 100.0, true);
    orr.optional_int("max_points_per_voxel", o.max_points_per_voxel, 1, 10000);
    orr.optional_double("max_range", o.max_range, 1.0, 1000.0);
    orr.optional_double("min_range", o.min_range, 0.0, 100.0);
    orr.optional_double("initial_threshold", o.initial_threshold, 0.0, 100.0, true);
    orr.optional_double("fixed_gate", o.fixed_gate, 0.0, 100.0);
    orr.optional_double("gm_scale", o.gm_scale, -1.0, 1e6);
    orr.optional_double("plane_sigma", o.plane_sigma, 0.0, 100.0, true);
    orr.optional_double("point_sigma", o.point_sigma, 0.0, 100.0, true);
    orr.optional_bool("use_nonplanar", o.use_nonplanar);
    orr.optional_int("min_planar_keypoints", o.min_planar_keypoints, 0);
    orr.optional_double("qc_translation", o.qc_translation, 0.0, 1e9, true);
    orr.optional_double("qc_rotation", o.qc_rotation, 0.0, 1e9, true);
    orr.optional_bool("use_motion_prior", o.use_motion_prior);
    orr.optional_bool("continuous_time", o.continuous_time);
    std::string solver = o.solver == odometry::SolverKind::kCeres ? "ceres" : "gauss_newton";
    orr.optional_string("solver", solver, {"gauss_newton", "ceres"});
    o.solver = solver == "ceres" ? odometry::SolverKind::kCeres : odometry::SolverKind::kGaussNewton;
    std::string normals = o.normal_source == odometry::NormalSource::kMap ? "map" : "keypoint";
    orr.optional_string("normal_source", normals, {"keypoint", "map"});
    o.normal_source = normals == "map" ? odometry::NormalSource::kMap : odometry::NormalSource::kKeypoint;
    orr.optional_int("max_iterations", o.max_iterations, 1, 10000);
    orr.optional_int("min_matches", o.min_matches, 0);
    orr.optional_double("first_frame_refine", o.first_frame_refine, 0.0, 1.0);
    orr.optional_doubles("initial_speeds", o.initial_speeds, -100.0, 100.0);
    orr.finish();
  }
  {
    auto err = stages.child("errors");
    err.optional_int("kappa", job.kappa, 1, 1000);
    err.finish();
  }
  {
    auto cr = stages.child("cv");
    auto& c = job.cv;
    std::vector<std::string> dofs;
    cr.optional_strings("dofs", dofs);
    if (!dofs.empty()) {
      c.dofs.clear();
      for (const auto& s : dofs) {
        try {
          c.dofs.push_back(dof_from_string(s));
        } catch (const InputError& e) {
          cr.fail(cr.node()["dofs"], "dofs", e.what());
        }
      }
    }
    auto fr = cr.child("features");
    for (const char* name : {"x", "y", "z", "roll", "pitch", "yaw"}) {
      std::string f;
      fr.optional_string(name, f);
      if (f.empty()) continue;
      try {
        feature_parts(f);
      } catch (const InputError& e) {
        fr.fail(fr.node()[name], name, e.what());
      }
      c.features[dof_from_string(name)] = f;
    }
    fr.finish();
    for (Dof d : c.dofs) {
      if (!c.features.count(d)) c.features[d] = "normals3";
    }
    auto gr = cr.child("gp");
    std::string method = gp::to_string(c.gp.method);
    gr.optional_string("method", method, {"exact", "subset", "vfe"});
    c.gp.method = gp::method_from_string(method);
    gr.optional_int("inducing_points", c.gp.inducing_points, 1, 100000);
    gr.optional_int("subset_size", c.gp.subset_size, 1, 100000);
    gr.optional_int("restarts", c.gp.restarts, 1, 1000);
    gr.optional_int("max_iterations", c.gp.max_iterations, 1, 100000);
    gr.optional_int("seed", c.gp.seed, 0);
    gr.optional_int("vfe_init_subset", c.gp.vfe_init_subset, 0, 100000);
    gr.optional_bool("standardize", c.gp.standardize);
    gr.finish();
    cr.optional_double("variance_gate", c.variance_gate, 0.0, 1e6);
    std::string selection = c.select_by_inner_cv ? "inner_cv" : "always_gp";
    cr.optional_string("selection", selection, {"inner_cv", "always_gp"});
    c.select_by_inner_cv = selection == "inner_cv";
    std::string inputs = to_string(c.inputs);
    cr.optional_string("inputs", inputs, {"frame", "window"});
    c.inputs = input_window_from_string(inputs);
    cr.optional_int("input_smoothing", c.input_smoothing, 0, 100000);
    cr.optional_int("slow_inputs", c.slow_inputs, 0, 100000);
    cr.optional_double("target_clip", c.target_clip, 0.0, 1e6);
    cr.optional_double("selection_min_t", c.selection_min_t, 0.0, 1e6);
    cr.optional_double("selection_max_harm", c.selection_max_harm, 0.0, 1e6);
    cr.optional_double("selection_harm_level", c.selection_harm_level, 0.5, 0.999);
    cr.optional_doubles("selection_scales", c.selection_scales, 0.0, 2.0);
    if (c.selection_scales.empty())
      cr.fail(cr.node()["selection_scales"], "selection_scales", "expected at least one factor");
    cr.optional_int("selection_min_sequences", c.selection_min_sequences, 2, 100000);
    cr.finish();
  }
  {
    auto mr = stages.child("map");
    mr.optional_double("resolution", job.map.resolution, 0.01, 10.0);
    mr.optional_double("max_range", job.map.max_range, 1.0, 1000.0);
    mr.optional_int("every_kth_frame", job.map.every_kth_frame, 1);
    mr.optional_bool("keypoints_only", job.map.keypoints_only);
    mr.finish();
  }
  stages.finish();
  top.finish();

  try {
    cloud::validate(job.extract.config);
    job.odometry.validate();
    job.cv.gp.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(with_overrides(file, overrides) + ": " + e.what());
  } catch (const std::runtime_error& e) {  // InputError
    throw InputError(with_overrides(file, overrides) + ": " + e.what());
  }

  const std::string base = std::string(kVersion) + dump(root["dataset"]);
  const auto st = root["stages"];
  auto sub = [&](const char* k) { return st ? dump(st[k]) : std::string("~"); };
  // The resolved ground-sample count joins the YAML text: its default lives in code.
  job.stage_hash["extract"] =
      fnv1a(base + sub("extract") + "|ground_keypoints=" + std::to_string(job.extract.config.ground_samples.count));
  // The resolved odometry settings join the YAML text: their defaults live in code.
  job.stage_hash["odometry"] = fnv1a(job.stage_hash["extract"] + sub("odometry") + "|" + job.odometry.fingerprint());
  job.stage_hash["errors"] = fnv1a(job.stage_hash["odometry"] + std::to_string(job.kappa));
  // The resolved cv settings join the YAML text: their defaults live in code.
  job.stage_hash["cv"] =
      fnv1a(job.stage_hash["errors"] + sub("cv") + (job.cv.select_by_inner_cv ? "|inner_cv" : "|always_gp") + "|" +
            to_string(job.cv.inputs) + "|" + std::to_string(job.cv.input_smoothing) + "|" +
            std::to_string(job.cv.slow_inputs) + "|" + std::to_string(job.cv.target_clip) + "|" +
            std::to_string(job.cv.selection_min_t) + "|" + std::to_string(job.cv.selection_max_harm) + "|" +
            std::to_string(job.cv.selection_harm_level) + "|" + std::to_string(job.cv.variance_gate) + "|" +
            dofs_and_features(job.cv) + "|" + scales_fingerprint(job.cv.selection_scales) + "|" +
            std::to_string(job.cv.selection_min_sequences) + "|" + gp_fingerprint(job.cv.gp));
  // What a cv fit depends on (not the model selection, which reuses the fits: stage_cv.cpp).
  std::string fit = job.stage_hash["errors"] + "|" + to_string(job.cv.inputs) + "|" +
                    std::to_string(job.cv.input_smoothing) + "|" + std::to_string(job.cv.slow_inputs) + "|" +
                    std::to_string(job.cv.target_clip) + "|" + gp_fingerprint(job.cv.gp);
  for (const auto& [dof, feature] : job.cv.features) fit += "|" + to_string(dof) + "=" + feature;
  job.stage_hash["cv_fit"] = fnv1a(fit);
  job.stage_hash["map"] = fnv1a(job.stage_hash["odometry"] + sub("map"));
  return job;
}

}  // namespace

}  // namespace debias::pipeline
