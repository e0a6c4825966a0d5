// map: OctoMap (.bt) of a sequence's scans along each of its trajectories (odometry, corrected,
// ground truth), their sharpness without ground truth (mean map entropy, multi-view fraction),
// a top-down picture of them side by side, and a report over every mapped sequence.
//
// Outputs: <output>/maps/<seq>_<trajectory>.bt, <seq>_topdown.png, map_quality.{md,json}; in the
// the store a `map` group (<seq>/map.h5) whose attributes "<trajectory>_<figure>" hold the figures. Mapping one
// trajectory keeps the figures of the others (so `--trajectory gt` can be added later).
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sstream>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "debias/base/error.hpp"
#include "debias/base/text_file.hpp"
#include "debias/io/store.hpp"
#include "debias/map/build.hpp"
#include "debias/map/topdown.hpp"
#include "debias/pipeline/progress.hpp"
#include "debias/pipeline/stages.hpp"
#include "stage_files.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {
namespace {

const std::string kMap = "map";
const std::vector<std::string> kTrajectories = {"odometry", "corrected", "gt"};
// Returns nearer than this are the car itself or its mounting.
constexpr double kMinRange = 2.0;

// Figures stored per trajectory, in report order.
const std::vector<std::string> kIntFigures = {"frames",       "points",       "occupied_voxels",
                                              "leaves",       "memory_bytes", "entropy_queries",
                                              "entropy_used", "cloud_points", "cloud_stride"};
const std::vector<std::string> kDoubleFigures = {"multi_view_fraction", "mean_map_entropy", "mean_neighbours",
                                                 "insert_seconds", "entropy_seconds"};

struct Source {
  std::string name;
  geometry::Trajectory T_w_s;
  std::string poses_hash;  ///< what the poses came from, to tell a stale map
};

fs::path bt_path(const Job& job, const std::string& seq, const std::string& traj) {
  return job.output / "maps" / (seq + "_" + traj + ".bt");
}

/// Trajectory `name` from the stage file of `group` when it is complete for `settings_hash`;
/// its poses_hash is the file's identity, so a recomputed trajectory is mapped again.
std::optional<Source> stored(const Job& job, const SequenceSource& seq, const std::string& name,
                             const std::string& group, const std::string& settings_hash) {
  const fs::path file = stage_file(job, seq.name(), group);
  if (!fs::exists(file)) return std::nullopt;
  const io::H5Store store(file, io::H5Store::Mode::kRead);
  if (!store.is_complete(group, settings_hash)) return std::nullopt;
  return Source{name, store.read_poses(group + "/poses"), group + ":" + store.string_attribute(group, "identity")};
}

std::vector<Source> sources(const StageContext& ctx, const SequenceSource& seq) {
  const Job& job = ctx.job;
  const bool explicit_list = !ctx.options.trajectories.empty();
  const auto& wanted = explicit_list ? ctx.options.trajectories : kTrajectories;
  const fs::path where = job.store_dir() / seq.name();
  std::vector<Source> out;
  for (const auto& name : wanted) {
    std::optional<Source> found;
    if (name == "odometry") found = stored(job, seq, name, kOdometry, job.hash("odometry", seq.name()));
    if (name == "corrected") found = stored(job, seq, name, kCorrected, job.hash("correct"));
    if (name == "corrected" && !found) found = stored(job, seq, name, kApplied, job.hash("cv"));
    if (found) {
      out.push_back(std::move(*found));
    } else if (name == "gt" && seq.has_ground_truth()) {
      out.push_back({name, seq.ground_truth_velodyne(), "gt:" + seq.input_identity()});
    } else if (name != "odometry" && name != "corrected" && name != "gt") {
      throw InputError("map: unknown trajectory '" + name + "' (odometry, corrected or gt)");
    } else if (explicit_list) {
      throw InputError("map " + seq.name() + ": no " + name + " trajectory for this job in " + where.string() +
                       (name == "gt" ? " (the sequence has no ground truth)" : "; run its stage first"));
    }
    if (!out.empty() && out.back().name == name && out.back().T_w_s.size() != seq.size()) {
      throw InputError("map " + seq.name() + ": the " + name + " trajectory has " +
                       std::to_string(out.back().T_w_s.size()) + " poses for " + std::to_string(seq.size()) +
                       " frames (" + where.string() + ")");
    }
  }
  return out;
}

/// The scans (or, keypoints_only, the keypoints of `extract`) frame by frame.
map::FrameLoader loader(const Job& job, const SequenceSource& seq, const std::optional<io::H5Store>& extract) {
  if (job.map.keypoints_only) {
    if (!extract || !extract->is_complete(kExtract, job.hash("extract", seq.name()))) {
      throw InputError("map " + seq.name() + ": keypoints_only needs a complete extract stage in " +
                       stage_file(job, seq.name(), kExtract).string());
    }
    return [&store = *extract](std::size_t f) {
      const io::RowMatrixXf m = store.read_matrix_f(frame_path(kExtract + "/keypoints", f));
      std::vector<Eigen::Vector3f> pts(static_cast<std::size_t>(m.rows()));
      for (Eigen::Index i = 0; i < m.rows(); ++i) pts[static_cast<std::size_t>(i)] = m.row(i).head<3>().transpose();
      return pts;
    };
  }
  return [&seq](std::size_t f) {
    const io::Scan s = seq.scan(f);
    std::vector<Eigen::Vector3f> pts;
    pts.reserve(s.size());
    for (const auto& p : s.points) pts.emplace_back(p.x, p.y, p.z);
    return pts;
  };
}

void write_figures(io::H5Store& store, const std::string& t, const map::MapQuality& q, const std::string& poses_hash,
                   const std::string& bt) {
  const auto i64 = [](std::size_t v) { return static_cast<std::int64_t>(v); };
  const std::vector<std::int64_t> ints = {i64(q.stats.frames), i64(q.stats.points),       i64(q.stats.occupied_voxels),
                                          i64(q.stats.leaves), i64(q.stats.memory_bytes), i64(q.entropy.queries),
                                          i64(q.entropy.used), i64(q.cloud_points),       i64(q.cloud_stride)};
  const std::vector<double> doubles = {q.stats.multi_view_fraction, q.entropy.mean_entropy, q.entropy.mean_neighbours,
                                       q.insert_seconds, q.entropy_seconds};
  for (std::size_t i = 0; i < ints.size(); ++i) store.set_attribute(kMap, t + "_" + kIntFigures[i], ints[i]);
  for (std::size_t i = 0; i < doubles.size(); ++i) store.set_attribute(kMap, t + "_" + kDoubleFigures[i], doubles[i]);
  store.set_attribute(kMap, t + "_poses_hash", poses_hash);
  store.set_attribute(kMap, t + "_bt", bt);
}

/// Figures of one trajectory read back from a committed map group (empty when absent).
nlohmann::json read_figures(const io::H5Store& store, const std::string& t) {
  nlohmann::json j;
  if (!store.has_attribute(kMap, t + "_mean_map_entropy")) return j;
  for (const auto& f : kIntFigures) j[f] = store.int_attribute(kMap, t + "_" + f);
  for (const auto& f : kDoubleFigures) {
    const double v = store.double_attribute(kMap, t + "_" + f);
    j[f] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  }
  j["bt"] = store.string_attribute(kMap, t + "_bt");
  return j;
}

// Figures of the trajectories not remapped now, read from the last run's file so that they
// survive its rewrite: per trajectory its figures and its poses hash.
using KeptFigures = std::map<std::string, std::pair<nlohmann::json, std::string>>;

KeptFigures kept_figures(const io::H5Store& old, const std::vector<Source>& todo) {
  KeptFigures kept;
  for (const auto& t : kTrajectories) {
    const bool redo = std::any_of(todo.begin(), todo.end(), [&](const Source& s) { return s.name == t; });
    if (!redo && old.has_attribute(kMap, t + "_poses_hash"))
      kept[t] = {read_figures(old, t), old.string_attribute(kMap, t + "_poses_hash")};
  }
  return kept;
}

map::BuildConfig build_config(const Job& job) {
  map::BuildConfig bc;
  bc.map.resolution = job.map.resolution;
  bc.map.max_range = job.map.max_range;
  bc.map.min_range = kMinRange;
  bc.every_kth_frame = job.map.every_kth_frame;
  return bc;
}

// One map per trajectory to do, over the sequence's scans (or its stored keypoints).
std::vector<map::BuiltMap> build(const Job& job, const SequenceSource& seq, const std::vector<Source>& todo,
                                 const map::BuildConfig& bc) {
  std::vector<map::NamedTrajectory> trajs;
  std::string names;
  for (const auto& s : todo) {
    trajs.push_back({s.name, s.T_w_s});
    names += (names.empty() ? "" : ", ") + s.name;
  }
  const std::size_t mapped = (seq.size() + bc.every_kth_frame - 1) / bc.every_kth_frame;
  spdlog::info("map {}: {} frames along {} (resolution {} m, range {} m, {})", seq.name(), mapped, names,
               bc.map.resolution, bc.map.max_range, job.map.keypoints_only ? "keypoints" : "all points");
  Progress progress("map " + seq.name(), mapped);
  std::size_t shown = 0;
  std::optional<io::H5Store> extract;
  if (job.map.keypoints_only && fs::exists(stage_file(job, seq.name(), kExtract)))
    extract.emplace(stage_file(job, seq.name(), kExtract), io::H5Store::Mode::kRead);
  auto built = map::build_maps(bc, seq.size(), loader(job, seq, extract), trajs, [&](std::size_t done, std::size_t) {
    progress.advance(done - shown);
    shown = done;
  });
  progress.finish();
  return built;
}

// Writes each new map's .bt and the figures of all of them into the stage file.
void publish_maps(const Job& job, const SequenceSource& seq, const std::string& hash, const std::vector<Source>& todo,
                  const KeptFigures& kept, std::vector<map::BuiltMap>& built, const map::BuildConfig& bc) {
  Inputs inputs;
  for (const auto& s : todo) inputs.add(s.name, s.poses_hash);
  for (const auto& [t, fig] : kept) inputs.add(t, fig.second);
  io::H5Store store = begin_stage_file(stage_file(job, seq.name(), kMap), kMap, "map", hash, inputs);
  store.set_attribute(kMap, "resolution", job.map.resolution);
  store.set_attribute(kMap, "max_range", job.map.max_range);
  store.set_attribute(kMap, "min_range", kMinRange);
  store.set_attribute(kMap, "every_kth_frame", static_cast<std::int64_t>(job.map.every_kth_frame));
  store.set_attribute(kMap, "points", std::string(job.map.keypoints_only ? "keypoints" : "all"));
  store.set_attribute(kMap, "entropy_radius", bc.entropy.radius);
  store.set_attribute(kMap, "convention",
                      std::string("<trajectory>_mean_map_entropy: Razlaw et al. 2015, nats, lower is sharper; "
                                  "<trajectory>_multi_view_fraction: occupied voxels hit from > 1 frame"));
  for (std::size_t i = 0; i < built.size(); ++i) {
    map::evaluate(built[i], bc.entropy);
    const auto& q = built[i].quality;
    const fs::path bt = bt_path(job, seq.name(), todo[i].name);
    built[i].map.write_bt(bt);
    write_figures(store, todo[i].name, q, todo[i].poses_hash, fs::relative(bt, job.output).string());
    spdlog::info(
        "map {} {}: {} occupied voxels, multi-view {:.3f}, mean map entropy {:.4f} ({} of {} queries), {:.1f} MB tree "
        "-> {}",
        seq.name(), todo[i].name, q.stats.occupied_voxels, q.stats.multi_view_fraction, q.entropy.mean_entropy,
        q.entropy.used, q.entropy.queries, static_cast<double>(q.stats.memory_bytes) / 1e6, bt.string());
  }
  for (const auto& [t, fig] : kept) {
    for (const auto& f : kIntFigures) store.set_attribute(kMap, t + "_" + f, fig.first.at(f).get<std::int64_t>());
    for (const auto& f : kDoubleFigures)
      store.set_attribute(kMap, t + "_" + f, fig.first.at(f).is_null() ? NAN : fig.first.at(f).get<double>());
    store.set_attribute(kMap, t + "_bt", fig.first.at("bt").get<std::string>());
    store.set_attribute(kMap, t + "_poses_hash", fig.second);
  }
  publish_stage_file(store, kMap, job, seq.name());
}

// Picture: every map of this sequence on disk, before (odometry) and after correction, then gt.
void write_picture(const Job& job, const SequenceSource& seq, const std::vector<Source>& todo,
                   const std::vector<map::BuiltMap>& built) {
  std::vector<map::Panel> panels;
  for (const auto& t : kTrajectories) {
    auto it = std::find_if(todo.begin(), todo.end(), [&](const Source& s) { return s.name == t; });
    if (it != todo.end()) {
      panels.push_back({t, built[static_cast<std::size_t>(it - todo.begin())].map.occupied()});
    } else if (fs::exists(bt_path(job, seq.name(), t))) {
      panels.push_back({t, map::read_bt_occupied(bt_path(job, seq.name(), t))});
    }
  }
  for (auto& p : panels) p.label = seq.name() + " " + (p.label == "gt" ? std::string("ground truth") : p.label);
  map::write_topdown_png(job.output / "maps" / (seq.name() + "_topdown.png"), panels);
}

void map_sequence(const StageContext& ctx, const SequenceSource& seq) {
  const Job& job = ctx.job;
  const fs::path file = stage_file(job, seq.name(), kMap);
  const std::string hash = job.hash("map", seq.name());
  std::optional<io::H5Store> old;  // the figures of the last run, read-only
  if (fs::exists(file)) old.emplace(file, io::H5Store::Mode::kRead);
  const bool had = old && old->is_complete(kMap, hash);
  std::vector<Source> todo;
  for (auto& s : sources(ctx, seq)) {
    const bool fresh = had && old->has_attribute(kMap, s.name + "_poses_hash") &&
                       old->string_attribute(kMap, s.name + "_poses_hash") == s.poses_hash &&
                       fs::exists(bt_path(job, seq.name(), s.name));
    if (fresh && !ctx.options.force) {
      spdlog::info("map {} {}: complete for this job, skipped", seq.name(), s.name);
    } else {
      todo.push_back(std::move(s));
    }
  }
  if (todo.empty()) return;
  const KeptFigures kept = had ? kept_figures(*old, todo) : KeptFigures{};
  old.reset();
  const map::BuildConfig bc = build_config(job);
  std::vector<map::BuiltMap> built = build(job, seq, todo, bc);
  publish_maps(job, seq, hash, todo, kept, built, bc);
  write_picture(job, seq, todo, built);
}

std::string num(const nlohmann::json& j, const char* key, const char* format) {
  if (!j.contains(key) || j.at(key).is_null()) return "n/a";
  return fmt::format(fmt::runtime(format), j.at(key).get<double>());
}

void write_report(const StageContext& ctx) {
  const Job& job = ctx.job;
  nlohmann::json report;
  report["job"] = job.name;
  report["resolution_m"] = job.map.resolution;
  report["max_range_m"] = job.map.max_range;
  report["min_range_m"] = kMinRange;
  report["every_kth_frame"] = job.map.every_kth_frame;
  report["points"] = job.map.keypoints_only ? "keypoints" : "all";
  report["entropy_radius_m"] = map::EntropyConfig{}.radius;
  report["sequences"] = nlohmann::json::object();
  for (const auto& seq : ctx.sequences) {
    if (!fs::exists(stage_file(job, seq->name(), kMap))) continue;
    const io::H5Store store(stage_file(job, seq->name(), kMap), io::H5Store::Mode::kRead);
    if (!store.is_complete(kMap, job.hash("map", seq->name()))) continue;
    nlohmann::json s = nlohmann::json::object();
    for (const auto& t : kTrajectories) {
      auto f = read_figures(store, t);
      if (!f.empty()) s[t] = f;
    }
    if (s.contains("gt")) {
      for (auto& [t, f] : s.items()) {
        if (t == "gt" || f.at("mean_map_entropy").is_null() || s["gt"].at("mean_map_entropy").is_null()) continue;
        f["mean_map_entropy_minus_gt"] =
            f.at("mean_map_entropy").get<double>() - s["gt"].at("mean_map_entropy").get<double>();
        f["multi_view_fraction_minus_gt"] =
            f.at("multi_view_fraction").get<double>() - s["gt"].at("multi_view_fraction").get<double>();
      }
    }
    if (fs::exists(job.output / "maps" / (seq->name() + "_topdown.png"))) s["picture"] = seq->name() + "_topdown.png";
    report["sequences"][seq->name()] = s;
  }
  const fs::path dir = job.output / "maps";
  fs::create_directories(dir);
  base::write_file_atomically(dir / "map_quality.json", report.dump(2) + "\n");

  std::ostringstream md;
  md << "# Map quality: " << job.name << "\n\n";
  md << fmt::format(
      "OctoMap occupancy maps (resolution {} m; returns within {} - {} m; every {} frame(s); {}) of each sequence "
      "along "
      "each trajectory, written as `<seq>_<trajectory>.bt`.\n\n",
      job.map.resolution, kMinRange, job.map.max_range, job.map.every_kth_frame,
      job.map.keypoints_only ? "keypoints only" : "all points");
  md << "- **MME**: mean map entropy (Razlaw et al. 2015), the mean over points of 1/2 ln det(2 pi e Sigma) of the "
        "covariance of the map points within "
     << map::EntropyConfig{}.radius
     << " m, on the aggregated cloud in the world frame (a subsample of every scan, the same points for every "
        "trajectory). Nats; lower is sharper. Only differences between maps of the same scans mean something.\n"
        "- **Multi-view**: fraction of occupied voxels hit from more than one frame; higher means the scans agree.\n"
        "- **dMME vs gt**: MME minus the ground-truth map's MME (0 = as sharp as the ground truth).\n\n";
  md << "| Sequence | Trajectory | Frames | Occupied voxels | Multi-view | MME (nats) | dMME vs gt | Entropy points "
        "used | "
        "Tree memory (MB) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (auto& [name, s] : report["sequences"].items()) {
    for (const auto& t : kTrajectories) {
      if (!s.contains(t)) continue;
      const auto& f = s[t];
      md << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} / {} | {:.1f} |\n", name, t,
                        f.at("frames").get<std::int64_t>(), f.at("occupied_voxels").get<std::int64_t>(),
                        num(f, "multi_view_fraction", "{:.3f}"), num(f, "mean_map_entropy", "{:.4f}"),
                        num(f, "mean_map_entropy_minus_gt", "{:+.4f}"), f.at("entropy_used").get<std::int64_t>(),
                        f.at("entropy_queries").get<std::int64_t>(),
                        static_cast<double>(f.at("memory_bytes").get<std::int64_t>()) / 1e6);
    }
  }
  md << "\nPictures (top-down, highest occupied voxel per pixel coloured by height; panels share extent and colour "
        "scale):";
  for (auto& [name, s] : report["sequences"].items())
    if (s.contains("picture")) md << " `" << s["picture"].get<std::string>() << "`";
  md << "\n";
  base::write_file_atomically(dir / "map_quality.md", md.str());
  spdlog::info("map: {}", (dir / "map_quality.md").string());
}

}  // namespace

void run_map(const StageContext& ctx) {
  // One sequence at a time: the maps of one sequence already use every thread (rays of a scan,
  // trajectories, entropy queries), and a full sequence's maps are the memory peak.
  for (const auto& seq : ctx.selected()) map_sequence(ctx, *seq);
  write_report(ctx);
}

}  // namespace debias::pipeline
