#pragma once
// PCD and PLY scans through PCL (the only translation unit that includes PCL headers).
#include <filesystem>

#include "debias/io/point_fields.hpp"
#include "debias/io/scan.hpp"

namespace debias::io {

/// Reads a .pcd or .ply file (by extension; binary or ASCII, fields in any order and of any
/// numeric type): x, y, z required, intensity from the first of intensity_field_names() present
/// (0 otherwise), per-point times raw from `times` (see point_fields.hpp). Non-finite points are
/// dropped and counted. Errors name the file.
DecodedCloud read_point_cloud_fields(const std::filesystem::path& path, const PointTimeOptions& times);
/// The points alone (time fields ignored).
Scan read_point_cloud_file(const std::filesystem::path& path);
/// Writes a binary PCD with fields x y z intensity.
void write_pcd(const std::filesystem::path& path, const Scan& scan);

}  // namespace debias::io
