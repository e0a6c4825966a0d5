#pragma once
// Plots of trajectories and of the KITTI metric, as standalone SVG files (no plotting library:
// the figures are simple and SVG is text a reviewer can diff).
#include <filesystem>
#include <string>
#include <vector>

#include "debias/eval/kitti_metric.hpp"

namespace debias::eval {

namespace fs = std::filesystem;

/// Which axes are "up" for a trajectory: KITTI camera-0 (x right, y down, z forward; top view is
/// the x-z plane, height is -y) or Velodyne (x forward, y left, z up; top view x-y, height z).
enum class PoseFrame { camera, velodyne };

struct LabelledTrajectory {
  std::string label;  ///< e.g. "ground truth", "odometry", "corrected"
  Trajectory poses;   ///< T_w_s in the frame given to the plot
};

/// Two panels: the top view with equal aspect ratio, and the height profile against the distance
/// travelled along the first trajectory (put the ground truth first). Any number of trajectories;
/// the first is drawn black, the others in a colour-blind-safe palette. Throws std::runtime_error
/// when the file cannot be written, std::invalid_argument when there is nothing to plot.
void write_trajectory_svg(const fs::path& path, const std::vector<LabelledTrajectory>& trajectories,
                          const std::string& title, PoseFrame frame = PoseFrame::camera);

struct LabelledLengthErrors {
  std::string label;
  std::vector<LengthMetrics> per_length;  ///< e.g. Totals::per_length or SequenceMetrics::per_length
};

/// Translational (%) and rotational (deg/100 m) error against segment length, one line per run,
/// as in the paper's test-sequence figure. Lengths without segments are left out of a line.
void write_segment_error_svg(const fs::path& path, const std::vector<LabelledLengthErrors>& runs,
                             const std::string& title);

}  // namespace debias::eval
