#pragma once
// Whether a drive's odometry stayed registered to its own map, from its per-frame inlier
// fractions alone (no ground truth). A frame-level check compares a frame with the recent ones
// (the basin retry, the suspect flag), so a drive that is wrong from its start on looks like
// itself throughout and passes them all; this one compares the drive with well-registered ones.
#include <string>
#include <vector>

namespace debias::odometry {

/// A drive whose median inlier fraction lies below this is flagged as likely lost. Over the
/// correction suite's 203 simulated drives (session 20) the two whose odometry failed (80 %
/// drift: about 0.3 m a frame estimated where the car moved 1.3 m, with no frame flagged) had
/// 0.52 and 0.56, every other drive at least 0.74; the real KITTI snippets have 0.77-0.80.
inline constexpr double kLostInlierFraction = 0.65;

/// The median of the inlier fractions of frames 1.. (frame 0 has no map to be matched against);
/// NaN for a drive of fewer than two frames.
[[nodiscard]] double median_inlier_fraction(const std::vector<double>& per_frame);

/// One line naming the sequence and its median when that lies below kLostInlierFraction; empty
/// otherwise (and for NaN).
[[nodiscard]] std::string lost_drive_warning(const std::string& sequence, double median);

}  // namespace debias::odometry
