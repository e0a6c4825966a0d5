#pragma once
// Internal: neighbourhood gathering for compute_geometry.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "debias/cloud/extract.hpp"

namespace debias::cloud::detail {

/// Finds the neighbourhood of point i (the point itself first) and writes it to `out`.
class NeighbourFinder {
 public:
  NeighbourFinder(const io::Scan& scan, const RangeImage& image, const ExtractionConfig& config);
  ~NeighbourFinder();
  NeighbourFinder(const NeighbourFinder&) = delete;
  NeighbourFinder& operator=(const NeighbourFinder&) = delete;

  /// Largest neighbourhood gather() can produce (size of the buffers a caller provides).
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  /// Returns the number of points written to out, or 0 when the neighbourhood is rejected
  /// (spans fewer than min_rings rings). `scratch` must hold capacity() entries too.
  std::size_t gather(std::size_t i, Eigen::Vector3f* out, std::vector<std::uint32_t>& scratch) const;

 private:
  std::size_t gather_image(std::size_t i, Eigen::Vector3f* out) const;
  std::size_t gather_tree(std::size_t i, Eigen::Vector3f* out, std::vector<std::uint32_t>& scratch) const;

  const io::Scan& scan_;
  const RangeImage& image_;
  const ExtractionConfig& config_;
  int per_ring_ = 1;
  std::size_t capacity_ = 0;
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace debias::cloud::detail
