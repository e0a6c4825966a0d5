#pragma once
// Test-only helpers: a tiny binary-PLY reader and a simple keypoint builder (voxel downsample,
// normals from the PCA of raw neighbours), so the odometry tests do not depend on the extract
// stage.
#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "debias/cloud/keypoint.hpp"
#include "debias/geometry/se3.hpp"

namespace debias::odometry::test {

/// Reads x, y, z (float) of a binary little-endian PLY whose vertex has only float properties.
std::vector<Eigen::Vector3f> read_ply_xyz(const std::filesystem::path& path);

/// First point per voxel of `voxel` metres; normal and planarity from the k nearest raw points.
/// A point is planar when (l1 + l2 + l3) / l1 > eps_p (the paper's rule, l1 smallest).
cloud::KeypointCloud simple_keypoints(const std::vector<Eigen::Vector3f>& points, double voxel, int k = 15,
                                      double eps_p = 30.0);

/// A synthetic "box world" scan: a street canyon (ground, two walls, posts, boxes) sampled as a
/// lidar at T_w_s would see it, as keypoints with exact normals. `time_span` > 0 spreads point
/// times over [-time_span, 0] and applies the motion `velocity` (STEAM body velocity) to them.
cloud::KeypointCloud box_world_scan(const geometry::Mat4& T_w_s, double time_span = 0.0,
                                    const geometry::Vec6& velocity = geometry::Vec6::Zero(), int azimuth_steps = 720);

}  // namespace debias::odometry::test
