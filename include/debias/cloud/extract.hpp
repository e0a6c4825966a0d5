#pragma once
// Keypoint extraction (paper, "Point-cloud downsampling"): a point is kept when
//   I r^2 > eps_I                                   (normalized intensity, Lambertian 1/r^2 undone)
// or when it is off the ground and
//   (l1 + l2 + l3) / l1 > eps_p                     (planarity of its k-neighbour covariance).
// Beyond the paper, a spatially even sample of ground points can be appended for the odometry
// (GroundSampleConfig), flagged kGroundSample.
#include <cstdint>
#include <limits>
#include <vector>

#include "debias/cloud/ground.hpp"
#include "debias/cloud/keypoint.hpp"
#include "debias/cloud/local_geometry.hpp"
#include "debias/cloud/range_image.hpp"
#include "debias/io/scan.hpp"

namespace debias::cloud {

/// How the k neighbours of a point are found.
enum class NeighbourSearch {
  /// Range image (default, fast): the k/(2w+1) nearest returns (3-D distance) on each of the
  /// point's ring and the w rings above and below, searched within +-column_window columns.
  /// Plain k-NN on a lidar sweep picks all k neighbours on the point's own ring where the
  /// rings are far apart (the road at 10 m: 3 cm along a ring, 40 cm across), a line whose
  /// covariance is degenerate; taking the same share from each ring is what k-NN gives on an
  /// evenly sampled surface.
  kRangeImage,
  /// Exact k nearest neighbours in 3-D with a k-d tree (nanoflann). For unstructured clouds;
  /// several times slower.
  kKdTree,
};

/// The two thresholds of the selection rule.
struct Thresholds {
  double eps_intensity = std::numeric_limits<double>::infinity();  ///< eps_I on I r^2 (m^2)
  double eps_planarity = std::numeric_limits<double>::infinity();  ///< eps_p on (l1 + l2 + l3) / l1
};

/// Ground keypoints for the odometry (not in the paper). The paper's rule keeps no planar ground
/// point unless it is bright, so the few upward-facing planes left (walls' tops, car roofs, lane
/// markings) are all that fixes z, roll and pitch. This adds up to `count` ground points spread
/// evenly over the ground in the x-y plane: one per cell of a square grid whose cell size is
/// chosen per frame so that about `count` cells are occupied (the point nearest each cell's
/// centre), each with its own neighbourhood normal, kept when its planarity passes eps_p.
/// Bright ground points are already keypoints and are not sampled again.
struct GroundSampleConfig {
  int count = 0;            ///< ground samples per frame, at most (0 = off, the paper)
  float max_range = 50.0F;  ///< metres in x-y; farther ground rings are too sparse for a normal
  /// Neighbour distance for the samples' normals (metres): the road's rings are more than the
  /// default 1 m apart beyond about 15 m (HDL-64E), and a neighbourhood needs two rings.
  float max_neighbour_distance = 3.0F;
};

/// Everything extraction needs; plain values, defaults for a KITTI HDL-64E.
struct ExtractionConfig {
  int k = 12;                    ///< neighbours per point, the query included
  double eps_intensity = 1.0e9;  ///< eps_I; see choose_thresholds for the automatic choice
  double eps_planarity = 1.0e9;  ///< eps_p
  NeighbourSearch search = NeighbourSearch::kRangeImage;
  int ring_window = 1;                  ///< w: rings above and below searched (range image)
  int column_window = 4;                ///< columns left and right searched (range image)
  float max_neighbour_distance = 1.0F;  ///< metres; farther returns are not neighbours
  int min_rings = 2;                    ///< range image: neighbourhoods spanning fewer rings get no geometry
  RangeImageConfig image;
  GroundConfig ground;
  GroundSampleConfig ground_samples;

  [[nodiscard]] Thresholds thresholds() const { return {eps_intensity, eps_planarity}; }
  void set_thresholds(const Thresholds& t) {
    eps_intensity = t.eps_intensity;
    eps_planarity = t.eps_planarity;
  }
};

/// Per-point quantities of one scan (all vectors have one entry per scan point).
struct FrameGeometry {
  std::vector<float> normalized_intensity;  ///< I r^2
  std::vector<std::uint8_t> ground;         ///< 1 = ground
  std::vector<std::uint8_t> computed;  ///< != 0: the neighbourhood geometry below was computed (2: a ground sample)
  std::vector<LocalGeometry> local;    ///< meaningful where computed (and local.valid)
  std::vector<std::uint32_t>
      ground_samples;  ///< ascending indices of the sampled ground points (computed, with normal)
  std::size_t ground_points = 0;
  bool ring_ordered = false;
  std::vector<std::uint16_t> laser;  ///< per point, its ring counted from the bottom when ring_ordered; else empty
};

/// Computes ground flags and I r^2 for every point, and the neighbourhood geometry for the
/// points that can become keypoints: every off-ground point (planarity candidate) and every point
/// with I r^2 > eps_intensity (kept anyway, needs its normal). Ground points below eps_I are
/// skipped, which saves about half of the work on a road scene; the ground samples (if enabled)
/// are computed too. Single-threaded.
FrameGeometry compute_geometry(const io::Scan& scan, const ExtractionConfig& config);
/// Same, reusing the memory of `geometry` (for loops over frames).
void compute_geometry(const io::Scan& scan, const ExtractionConfig& config, FrameGeometry& geometry);
/// Same numbers, the neighbourhood loop split over TBB tasks (each point is independent, so
/// the result does not depend on the thread count).
FrameGeometry compute_geometry_parallel(const io::Scan& scan, const ExtractionConfig& config);
void compute_geometry_parallel(const io::Scan& scan, const ExtractionConfig& config, FrameGeometry& geometry);

/// Applies the selection rule to computed geometry; keypoints keep the scan order. Then appends
/// the ground samples whose planarity passes eps_p (flags kGroundSample | kGround | kPlanar).
KeypointCloud select_keypoints(const io::Scan& scan, const FrameGeometry& geometry, const Thresholds& thresholds);

/// compute_geometry + select_keypoints. Deterministic and single-threaded, for one TBB task per
/// frame. Its working memory (~10 MB) is kept per thread and reused by the next call, because
/// first-touch page faults on fresh buffers cost as much as the geometry itself.
KeypointCloud extract_keypoints(const io::Scan& scan, const ExtractionConfig& config);
/// Internally parallel variant; identical output.
KeypointCloud extract_keypoints_parallel(const io::Scan& scan, const ExtractionConfig& config);

/// How choose_thresholds splits the keypoint budget.
struct ThresholdOptions {
  /// Share of the target fraction given to the intensity rule: eps_I is the quantile of I r^2
  /// over all sample points above which intensity_share * target of them lie. eps_p is then
  /// the planarity quantile over the off-ground points not already kept for intensity that
  /// fills the rest of the budget. Planar points get most of it by default because they carry
  /// the point-to-plane constraints; the intensity rule is the paper's fallback for scenes
  /// without planes.
  double intensity_share = 0.25;
};

/// Evenly spaced frame indices for choose_thresholds: min(frames, max_samples) of them,
/// index j * frames / n (always includes frame 0).
std::vector<std::size_t> threshold_sample_frames(std::size_t frames, std::size_t max_samples = 20);

/// Throws InputError naming the first bad field (k < 3, negative windows,
/// non-positive distances, thresholds NaN, image columns < 16).
void validate(const ExtractionConfig& config);

/// Automatic thresholds, chosen once per sequence from a sample of its frames so that the kept
/// fraction over the sample equals target_fraction (paper: about 5 %), up to ties. Ground samples
/// play no part (they are extra to the budget). Throws
/// std::invalid_argument for a target outside (0, 1) or an empty sample.
Thresholds choose_thresholds(const std::vector<io::Scan>& sample, double target_fraction,
                             const ExtractionConfig& config = {}, const ThresholdOptions& options = {});

}  // namespace debias::cloud
