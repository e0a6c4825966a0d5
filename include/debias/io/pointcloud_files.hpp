#pragma once
// PCD and PLY scans through PCL (the only translation unit that includes PCL headers).
#include <filesystem>

#include "debias/io/scan.hpp"

namespace debias::io {

/// Reads a .pcd or .ply file (by extension) into a Scan. Intensity is taken from an
/// `intensity` field when present (0 otherwise). Non-finite points are dropped and counted.
Scan read_point_cloud_file(const std::filesystem::path& path);
/// Writes a binary PCD with fields x y z intensity.
void write_pcd(const std::filesystem::path& path, const Scan& scan);

}  // namespace debias::io
