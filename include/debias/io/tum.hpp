#pragma once
// TUM trajectories ("time tx ty tz qx qy qz qw", one pose a line, the format evo and the TUM
// RGB-D tools read) and the association of stamped poses by time.
#include <filesystem>
#include <string>
#include <vector>

#include "debias/geometry/se3.hpp"

namespace debias::io {

namespace fs = std::filesystem;

/// Poses with a time stamp each (seconds), times strictly increasing.
struct StampedTrajectory {
  std::vector<double> times;
  geometry::Trajectory poses;
};

/// Reads a TUM file. Lines starting with '#' and blank lines are skipped; every other line must
/// hold 8 finite numbers, a quaternion of norm 1 within 1e-3 (it is normalized) and a time
/// later than the line before (errors name file and line).
StampedTrajectory read_tum(const fs::path& path);
/// Writes a TUM file (times %.9f, the rest with full double precision), through a temporary
/// name and a rename.
void write_tum(const fs::path& path, const std::vector<double>& times, const geometry::Trajectory& poses);

enum class PoseFormat { kKitti, kTum };
/// KITTI (12 numbers a line) or TUM (8), told by the first line that is not blank or a comment;
/// InputError naming the file and line otherwise.
PoseFormat detect_pose_format(const fs::path& path);
std::string to_string(PoseFormat format);

/// For each of `query` (increasing), the index of the nearest of `reference` (increasing) when
/// it is at most `max_diff` seconds away, else -1.
std::vector<long> associate_by_time(const std::vector<double>& reference, const std::vector<double>& query,
                                    double max_diff);

/// The poses of `gt` at `times`: a stamp within 1 us of a ground-truth stamp takes that pose,
/// one between two stamps at most `max_gap` s apart their interpolation. InputError (naming
/// `where` and the frame) for a time outside the ground truth or in a wider gap.
geometry::Trajectory poses_at_times(const StampedTrajectory& gt, const std::vector<double>& times, double max_gap,
                                    const std::string& where);

}  // namespace debias::io
