#pragma once
// Names and shapes in the per-sequence store (documented in schemas/store.md).
#include <cstdio>
#include <string>

#include "debias/cloud/keypoint.hpp"
#include "debias/io/store.hpp"

namespace debias::pipeline {

inline const std::string kExtract = "extract";
inline const std::string kOdometry = "odometry";
inline const std::string kErrors = "errors";
inline const std::string kCorrected = "corrected";
inline const std::string kApplied = "applied";
inline const std::string kLasers = "lasers";          ///< calibrate: a drive's per-laser equations at its truth
inline const std::string kCalibrated = "calibrated";  ///< calibrate: the odometry with the other drives' calibration

/// "<group>/000123": the dataset of one frame.
inline std::string frame_path(const std::string& group, std::size_t frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", frame);
  return group + "/" + buf;
}

/// Keypoint columns: x y z nx ny nz planarity normalized_intensity time flags laser. Stores
/// written before the laser column (10 columns) still read, with the laser unknown.
inline constexpr int kKeypointColumns = 11;
/// Part of the extract stage's key: raised when the keypoints written for the same data and
/// settings change, so older stores are extracted again. 1: a frame's lasers are known only when
/// its ring count is plausible (a split ring had shifted every id above it).
inline constexpr int kKeypointRevision = 1;

inline io::DatasetMeta keypoint_meta() {
  return {"m|m|m|1|1|1|1|m^2|s|flags|1", "sensor",
          std::string("columns x y z nx ny nz planarity(l1+l2+l3)/l1 I*r^2 time flags(") + cloud::kKeypointFlagsDoc +
              ") laser(ring from the bottom, -1 unknown)"};
}

io::RowMatrixXf keypoints_to_matrix(const cloud::KeypointCloud& cloud);
cloud::KeypointCloud keypoints_from_matrix(const io::RowMatrixXf& m);
/// Frame `frame`'s keypoints from an extract stage file (with the has_times flag it was stored with).
cloud::KeypointCloud read_keypoints(const io::H5Store& extract, std::size_t frame);

}  // namespace debias::pipeline
