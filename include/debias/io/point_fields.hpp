#pragma once
// Points from a buffer of named fields (the layout PCD, PLY and sensor_msgs/PointCloud2 share):
// x, y, z required, intensity and a per-point time optional, any order and numeric type.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "debias/io/scan.hpp"

namespace debias::io {

/// One field of a point (PCL's and sensor_msgs' datatype codes: 1 int8, 2 uint8, 3 int16,
/// 4 uint16, 5 int32, 6 uint32, 7 float32, 8 float64; PCL adds 9 int64, 10 uint64).
struct FieldLayout {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

/// A cloud as laid out in memory: `height` rows of `width` points, `point_step` bytes a point,
/// `row_step` bytes a row.
struct CloudLayout {
  std::vector<FieldLayout> fields;
  std::uint32_t width = 0, height = 0, point_step = 0, row_step = 0;
  bool big_endian = false;
};

/// The fields read for intensity, in order of preference.
inline const std::vector<std::string>& intensity_field_names() {
  static const std::vector<std::string> n = {"intensity", "reflectance", "scalar_intensity", "i"};
  return n;
}
/// The fields read as per-point time, in order of preference.
inline const std::vector<std::string>& time_field_names() {
  static const std::vector<std::string> n = {"t", "time", "timestamp", "offset_time"};
  return n;
}

enum class TimeUnit { kAuto, kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };
/// What a per-point time is measured from: the frame's time stamp (debias' convention: the
/// stamp is mid-sweep, times in [-period/2, period/2)) or the start of the sweep (most drivers:
/// the stamp is the first firing, times in [0, period)).
enum class TimeReference { kAuto, kStamp, kSweepStart };

/// How per-point times are read. `unit` and `reference` are resolved per sequence from its
/// first scan (resolve_point_times) and then held for every frame.
struct PointTimeOptions {
  bool enabled = true;  ///< false: time fields are ignored (the scans are taken as deskewed)
  std::string field;    ///< "" = the first of time_field_names() present
  TimeUnit unit = TimeUnit::kAuto;
  TimeReference reference = TimeReference::kAuto;
  /// Seconds subtracted from every converted time (half the frame period for kSweepStart, so
  /// the times become debias' mid-sweep ones); set by resolve_point_times.
  double shift = 0.0;
};

/// A scan decoded from a cloud layout, its per-point times still raw (in the file's unit).
struct DecodedCloud {
  Scan scan;  ///< points; scan.times empty (see raw_times)
  std::vector<double> raw_times;
  std::string time_field;  ///< the field the times came from, "" without
};

/// Decodes `data` (`size` bytes) laid out as `layout`. `where` names the source in errors
/// ("point cloud file 'a.pcd'", "bag 'x.bag' topic /points message 12"). Throws InputError
/// when x, y or z is missing, a field reaches past a point or the data is shorter than its
/// points. Non-finite points are dropped (and their times) and counted.
DecodedCloud decode_cloud(const CloudLayout& layout, const std::uint8_t* data, std::size_t size,
                          const std::string& where, const PointTimeOptions& times);

/// Resolves `options.unit` (auto: by the span of one sweep's raw times), `reference` (auto:
/// sweep start when every time is >= 0) and `shift` from a sequence's first scan and its frame
/// period, so every frame is read alike. Throws InputError (naming `where`) when the times span
/// more than one sweep in the resolved unit.
PointTimeOptions resolve_point_times(const PointTimeOptions& options, const DecodedCloud& first, double frame_period,
                                     const std::string& where);

/// Seconds per raw unit.
double seconds_per_unit(TimeUnit unit);
std::string to_string(TimeUnit unit);

/// Converts raw times to debias' (seconds from the mid-sweep frame stamp) into cloud.scan.times
/// and checks each: not finite or beyond +-0.25 s is an InputError naming `where` and the point.
/// Times that are all equal (a driver writing zeros) are dropped: the scan is taken as deskewed.
void convert_point_times(DecodedCloud& cloud, const PointTimeOptions& resolved, const std::string& where);

}  // namespace debias::io
