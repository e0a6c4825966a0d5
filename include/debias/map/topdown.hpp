#pragma once
// Top-down pictures of occupancy maps: each occupied voxel seen from above (+z), the highest one
// per pixel, coloured by its height on a colour scale shared by all panels. Panels (one per
// trajectory: odometry, corrected, ground truth) are drawn side by side at the same scale and
// world extent, so a smeared wall or a loop that does not close reads directly across them.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "debias/map/occupancy_map.hpp"

namespace debias::map {

struct Panel {
  std::string label;          ///< drawn above the panel (upper case letters, digits, - . : / ( ) %)
  std::vector<Voxel> voxels;  ///< occupied voxels, world frame
};

struct TopDownOptions {
  double pixel_size = 0.0;        ///< metres per pixel; 0 = the smallest voxel edge
  int max_panel_pixels = 900;     ///< the pixel size grows until a panel fits in this many pixels
  double z_low_quantile = 0.02;   ///< colour scale from this quantile of voxel heights...
  double z_high_quantile = 0.98;  ///< ...to this one (robust to a few stray voxels)
};

/// Writes the panels side by side as an RGB PNG with a colour bar (height) and a scale bar.
/// Throws InputError when the file cannot be written.
void write_topdown_png(const std::filesystem::path& path, const std::vector<Panel>& panels,
                       const TopDownOptions& options = {});

/// An 8-bit RGB image, rows top to bottom, 3 bytes a pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  RgbImage(int w, int h, std::uint8_t grey)
      : width(w), height(h), rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, grey) {}
  void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b);
  /// Text in a 5x7 pixel font, `scale` pixels per font pixel; unknown characters are blank.
  void text(int x, int y, const std::string& s, int scale, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

/// PNG encoder (zlib deflate, filter 0, no interlace). Throws InputError on a write failure.
void write_png(const std::filesystem::path& path, const RgbImage& image);

/// Height colour scale (t in [0, 1], blue - cyan - green - yellow - red).
void height_colour(double t, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b);

}  // namespace debias::map
