// `debias simulate`: writes a simulated KITTI-layout sequence driven by a KITTI pose file or a
// built-in path.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "debias/base/error.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"

namespace debias::cli {
namespace {

struct SimulateArgs {
  std::string trajectory, calib, times, out, sequence = "00", path, sensor = "hdl64", biases = "none";
  std::string combine = "leading_edge";
  double length = 200.0, speed = 10.0;
  std::size_t frames = 0, first = 0;
  std::uint64_t seed = 1;
  int threads = 0, azimuth_steps = 0;
  bool deskew = false, no_noise = false;
};

void run_simulate(const SimulateArgs& a) {
  if (a.trajectory.empty() == a.path.empty()) throw InputError("simulate: give exactly one of --trajectory or --path");
  sim::SimTrajectory traj;
  if (!a.trajectory.empty()) {
    traj = sim::load_kitti_trajectory(a.trajectory,
                                      a.calib.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.calib),
                                      a.times.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.times),
                                      a.frames > 0 ? a.first + a.frames : 0);
  } else {
    sim::PathConfig pc;
    pc.kind = sim::parse_path_kind(a.path);
    pc.length = a.length;
    pc.speed = a.speed;
    traj = sim::builtin_path(pc);
    if (!a.calib.empty()) traj.calib = io::read_calib(a.calib, sim::kitti00_Tr());
  }
  if (a.first >= traj.T_w_s.size())
    throw InputError(fmt::format("simulate: --first {} but the trajectory has {} frames", a.first, traj.T_w_s.size()));

  sim::SimConfig cfg;
  cfg.seed = a.seed;
  cfg.sensor.model = sim::parse_sensor_model(a.sensor);
  cfg.sensor.azimuth_steps = a.azimuth_steps;
  if (a.no_noise) cfg.sensor.range_noise_sigma = 0.0, cfg.sensor.dropout_probability = 0.0;
  if (a.biases == "all")
    cfg.biases = sim::BiasConfig::all();
  else if (a.biases != "none") {
    // Comma list of sources: calibration,footprint,walk,motion
    std::size_t pos = 0;
    const std::string s = a.biases + ",";
    while (pos < s.size()) {
      const auto e = s.find(',', pos);
      const std::string name = s.substr(pos, e - pos);
      if (name == "calibration")
        cfg.biases.calibration.enabled = true;
      else if (name == "footprint")
        cfg.biases.footprint.enabled = true;
      else if (name == "walk")
        cfg.biases.range_walk.enabled = true;
      else if (name == "motion")
        cfg.biases.motion.enabled = true;
      else if (!name.empty())
        throw InputError("simulate: unknown bias '" + name +
                         "' (all, none, or a list of calibration,footprint,walk,motion)");
      pos = e + 1;
    }
  }
  cfg.biases.footprint.combine = sim::parse_footprint_combine(a.combine);
  cfg.deskew = a.deskew;

  const std::size_t last = a.frames > 0 ? std::min(traj.T_w_s.size(), a.first + a.frames) : traj.T_w_s.size();
  auto run = [&] {
    const sim::Simulator simulator(cfg, traj.T_w_s, traj.times);
    sim::WriteOptions opt;
    opt.calib = traj.calib;
    opt.first = a.first;
    opt.last = last;
    const auto t0 = std::chrono::steady_clock::now();
    double last_print = -1.0;
    opt.progress = [&](std::size_t done, std::size_t total) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (done != total && el - last_print < 0.5) return;  // a few updates a second is enough
      last_print = el;
      const double fps = done / std::max(el, 1e-9);
      std::fprintf(stderr, "\rsimulate %s: %zu/%zu frames, %.1f frames/s, %.0f s left   ", a.sequence.c_str(), done,
                   total, fps, (total - done) / std::max(fps, 1e-9));
      if (done == total) std::fprintf(stderr, "\n");
    };
    sim::write_kitti_sequence(simulator, a.out, a.sequence, opt);
    spdlog::info("wrote {} frames of sequence {} to {}", last - a.first, a.sequence, a.out);
  };
  if (a.threads > 0) {
    // A local arena, not a process-global limit.
    tbb::task_arena arena(a.threads);
    arena.execute(run);
  } else {
    run();
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* cmd = app.add_subcommand("simulate", "write a simulated KITTI-layout sequence (lidar simulator)");
  cmd->add_option("--trajectory", args->trajectory, "KITTI pose file (camera-0 frame) to drive along");
  cmd->add_option("--calib", args->calib, "calib.txt with Tr (default: next to the poses, else KITTI 00's)");
  cmd->add_option("--times", args->times, "times.txt (default: next to the poses, else 10 Hz)");
  cmd->add_option("--path", args->path, "built-in path instead: straight, loop, hills, stop_and_go");
  cmd->add_option("--length", args->length, "built-in path length [m]")->capture_default_str();
  cmd->add_option("--speed", args->speed, "built-in path speed [m/s]")->capture_default_str();
  cmd->add_option("--out", args->out, "dataset root to write (sequences/NN, poses/NN.txt)")->required();
  cmd->add_option("--sequence", args->sequence, "sequence name, e.g. 04")->capture_default_str();
  cmd->add_option("--frames", args->frames, "number of frames (0 = all)");
  cmd->add_option("--first", args->first, "first frame of the trajectory to simulate");
  cmd->add_option("--sensor", args->sensor, "hdl64, hdl32, vlp16")->capture_default_str();
  cmd->add_option("--azimuth-steps", args->azimuth_steps, "firings per revolution (0 = model default)");
  cmd->add_option("--seed", args->seed, "world and noise seed")->capture_default_str();
  cmd->add_option("--biases", args->biases, "all, none, or a list: calibration,footprint,walk,motion")
      ->capture_default_str();
  cmd->add_option("--footprint-combine", args->combine,
                  sim::footprint_combine_names().written() + " (leading-edge is read too)")
      ->capture_default_str();
  cmd->add_flag("--deskew", args->deskew, "write motion-compensated scans (like the KITTI release) instead of raw");
  cmd->add_flag("--no-noise", args->no_noise, "no range noise and no random dropouts");
  cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
  cmd->callback([args] { run_simulate(*args); });
}

}  // namespace debias::cli
