#pragma once
// A scan organised as an image: one row per laser ring, one column per azimuth step. Neighbour
// search and ground segmentation walk this image instead of a k-d tree (an order of magnitude
// faster on a 64-beam sweep, and the ring structure is what lidar geometry is made of).
#include <cstdint>
#include <vector>

#include "debias/io/scan.hpp"

namespace debias::cloud {

/// How rows are assigned.
struct RangeImageConfig {
  int columns = 2048;  ///< azimuth bins over 360 degrees (HDL-64E at 10 Hz: ~2000 points a ring)
  int min_rings = 8;   ///< ring detection from scan order is trusted for [min_rings, max_rings]
  int max_rings = 256;
  int fallback_rows = 64;  ///< rows when the scan is not stored ring by ring (elevation bins)
  float min_range = 0.5F;  ///< metres; closer points are treated as invalid (no geometry, no ground)
};

/// Row/column of every point plus the image of point indices.
///
/// Rows: KITTI .bin stores the 64 rings one after another, each in increasing azimuth starting
/// at the front (azimuth 0, x axis); a ring ends where the azimuth crosses from quadrant IV
/// (x > 0, y < 0) into quadrant I. If that finds an implausible number of rings, rings that
/// start behind the sensor are tried (a wrap across +-pi between two x < 0 returns; the
/// simulator's layout). If neither fits (shuffled points, another layout), rows are elevation
/// bins instead. Rings must be stored in elevation order (top to bottom or bottom to top). Rows are
/// numbered from the top (largest elevation) down in both cases.
/// Columns: col = floor((atan2(y, x) + pi) / 2 pi * columns).
/// Several points may fall into one pixel; the image keeps the first (scan order), the others
/// still know their row and column and find their neighbours through the image.
struct RangeImage {
  /// A pixel: the coordinates of its point stored inline so that neighbour search reads the
  /// image row by row instead of jumping through the scan.
  struct Cell {
    float x = 0.0F, y = 0.0F, z = 0.0F;
    std::int32_t index = -1;  ///< point index or -1 (empty)
  };
  int rows = 0;
  int columns = 0;
  bool ring_ordered = false;          ///< rows came from scan order (true) or elevation bins
  std::vector<Cell> pixels;           ///< rows * columns, row-major
  std::vector<std::uint16_t> row;     ///< per point
  std::vector<std::uint16_t> column;  ///< per point
  std::vector<float> range;           ///< per point, metres (3-D)
  std::vector<std::uint8_t> valid;    ///< per point: range >= min_range

  [[nodiscard]] const Cell& at(int r, int c) const {
    return pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(c)];
  }
};

RangeImage build_range_image(const io::Scan& scan, const RangeImageConfig& config = {});
/// Same, reusing the memory of `image` (page faults on fresh buffers cost more than the work).
void build_range_image(const io::Scan& scan, const RangeImageConfig& config, RangeImage& image);

}  // namespace debias::cloud
