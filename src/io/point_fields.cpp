#include "debias/io/point_fields.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "debias/base/error.hpp"

namespace debias::io {
namespace {

std::size_t datatype_size(std::uint8_t t) {
  switch (t) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
    case 9:
    case 10:
      return 8;
    default:
      return 0;
  }
}

template <class T>
double load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

double read_value(const std::uint8_t* p, std::uint8_t t) {
  switch (t) {
    case 1:
      return load<std::int8_t>(p);
    case 2:
      return load<std::uint8_t>(p);
    case 3:
      return load<std::int16_t>(p);
    case 4:
      return load<std::uint16_t>(p);
    case 5:
      return load<std::int32_t>(p);
    case 6:
      return load<std::uint32_t>(p);
    case 7:
      return load<float>(p);
    case 8:
      return load<double>(p);
    case 9:
      return load<std::int64_t>(p);
    default:
      return load<std::uint64_t>(p);
  }
}

// A double beyond float's range has no float (the conversion is undefined): it becomes infinite,
// and its point is dropped as non-finite.
float to_float(double v) {
  return std::abs(v) <= std::numeric_limits<float>::max() ? static_cast<float>(v)
                                                          : std::numeric_limits<float>::infinity();
}

const FieldLayout* find_field(const CloudLayout& layout, const std::string& name) {
  for (const auto& f : layout.fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::string field_list(const CloudLayout& layout) {
  std::string out;
  for (const auto& f : layout.fields) out += (out.empty() ? "" : " ") + f.name;
  return out.empty() ? "none" : out;
}

// A field is read as one value; its bytes must lie inside the point.
void check_field(const FieldLayout& f, const CloudLayout& layout, const std::string& where) {
  const std::size_t size = datatype_size(f.datatype);
  if (size == 0) {
    throw InputError(where + ": field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
  }
  if (std::uint64_t{f.offset} + size > layout.point_step) {
    throw InputError(where + ": field '" + f.name + "' (offset " + std::to_string(f.offset) + ", " +
                     std::to_string(size) + " bytes) reaches past its " + std::to_string(layout.point_step) +
                     "-byte point");
  }
}

// The widest sweep a spinning lidar at 2 Hz or faster has, in seconds: beyond it a time is no
// offset within the sweep (an absolute time, or a wrong unit).
constexpr double kMaxSweepOffset = 0.25;

}  // namespace

double seconds_per_unit(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kMilliseconds:
      return 1e-3;
    case TimeUnit::kMicroseconds:
      return 1e-6;
    case TimeUnit::kNanoseconds:
      return 1e-9;
    default:
      return 1.0;
  }
}

std::string to_string(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kSeconds:
      return "s";
    case TimeUnit::kMilliseconds:
      return "ms";
    case TimeUnit::kMicroseconds:
      return "us";
    case TimeUnit::kNanoseconds:
      return "ns";
    default:
      return "auto";
  }
}

DecodedCloud decode_cloud(const CloudLayout& layout, const std::uint8_t* data, std::size_t size,
                          const std::string& where, const PointTimeOptions& times) {
  if (layout.big_endian) throw InputError(where + ": big-endian point data is not supported");
  const FieldLayout* axis[3] = {find_field(layout, "x"), find_field(layout, "y"), find_field(layout, "z")};
  for (int a = 0; a < 3; ++a) {
    if (axis[a] == nullptr) {
      throw InputError(where + ": no '" + std::string(1, static_cast<char>('x' + a)) +
                       "' field (x, y and z are required; found: " + field_list(layout) + ")");
    }
    check_field(*axis[a], layout, where);
  }
  const FieldLayout* intensity = nullptr;
  for (const auto& n : intensity_field_names())
    if (!intensity) intensity = find_field(layout, n);
  if (intensity) check_field(*intensity, layout, where);
  DecodedCloud out;
  const FieldLayout* time = nullptr;
  if (times.enabled) {
    if (!times.field.empty()) {
      time = find_field(layout, times.field);
      if (!time) {
        throw InputError(where + ": no per-point time field '" + times.field + "' (found: " + field_list(layout) + ")");
      }
    } else {
      for (const auto& n : time_field_names())
        if (!time) time = find_field(layout, n);
    }
  }
  if (time) {
    check_field(*time, layout, where);
    out.time_field = time->name;
  }
  const std::uint64_t points = std::uint64_t{layout.width} * layout.height;
  if (layout.point_step == 0 || std::uint64_t{layout.row_step} < std::uint64_t{layout.point_step} * layout.width ||
      std::uint64_t{layout.row_step} * layout.height > size) {
    throw InputError(where + ": " + std::to_string(points) + " points of " + std::to_string(layout.point_step) +
                     " bytes (rows of " + std::to_string(layout.row_step) + ") do not fit its " + std::to_string(size) +
                     " bytes of data");
  }
  out.scan.points.reserve(points);
  if (time) out.raw_times.reserve(points);
  for (std::uint32_t r = 0; r < layout.height; ++r) {
    const std::uint8_t* row = data + std::size_t{r} * layout.row_step;
    for (std::uint32_t c = 0; c < layout.width; ++c) {
      const std::uint8_t* p = row + std::size_t{c} * layout.point_step;
      // float32 fields stay the same float, so a KITTI scan in any format gives the same points.
      const auto value = [p](const FieldLayout& f) { return read_value(p + f.offset, f.datatype); };
      const float x = to_float(value(*axis[0]));
      const float y = to_float(value(*axis[1]));
      const float z = to_float(value(*axis[2]));
      const float i = intensity ? to_float(value(*intensity)) : 0.0F;
      if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(i))) {
        ++out.scan.dropped_nonfinite;
        continue;
      }
      out.scan.points.push_back({x, y, z, i});
      if (time) out.raw_times.push_back(value(*time));
    }
  }
  return out;
}

PointTimeOptions resolve_point_times(const PointTimeOptions& options, const DecodedCloud& first, double frame_period,
                                     const std::string& where) {
  PointTimeOptions r = options;
  if (first.raw_times.empty()) return r;
  const auto [lo_it, hi_it] = std::minmax_element(first.raw_times.begin(), first.raw_times.end());
  const double lo = *lo_it, hi = *hi_it, span = hi - lo;
  if (r.unit == TimeUnit::kAuto) {
    // One sweep lasts 0.05..0.5 s: its span tells the unit apart by factors of a thousand.
    r.unit = span < 2.0   ? TimeUnit::kSeconds
             : span < 2e3 ? TimeUnit::kMilliseconds
             : span < 2e6 ? TimeUnit::kMicroseconds
                          : TimeUnit::kNanoseconds;
    spdlog::info("{}: per-point times in field '{}' read as {} (they span {} raw units)", where, first.time_field,
                 to_string(r.unit), span);
  }
  const double s = seconds_per_unit(r.unit);
  if (span * s > 2 * kMaxSweepOffset) {
    throw InputError(where + ": the per-point times in field '" + first.time_field + "' span " +
                     std::to_string(span * s) + " s in unit " + to_string(r.unit) +
                     ", more than one sweep (give dataset.point_time.unit, or enabled: false)");
  }
  if (r.reference == TimeReference::kAuto) r.reference = lo >= 0.0 ? TimeReference::kSweepStart : TimeReference::kStamp;
  r.shift = r.reference == TimeReference::kSweepStart ? 0.5 * frame_period : 0.0;
  return r;
}

void convert_point_times(DecodedCloud& cloud, const PointTimeOptions& resolved, const std::string& where) {
  cloud.scan.times.clear();
  if (cloud.raw_times.empty()) return;
  const auto [lo, hi] = std::minmax_element(cloud.raw_times.begin(), cloud.raw_times.end());
  if (*lo == *hi) return;
  const double s = seconds_per_unit(resolved.unit);
  cloud.scan.times.resize(cloud.raw_times.size());
  for (std::size_t k = 0; k < cloud.raw_times.size(); ++k) {
    const double t = cloud.raw_times[k] * s - resolved.shift;
    if (!std::isfinite(t) || std::abs(t) > kMaxSweepOffset) {
      throw InputError(where + " point " + std::to_string(k) + ": time " + std::to_string(cloud.raw_times[k]) + " " +
                       to_string(resolved.unit) + " is " + std::to_string(t) +
                       " s from the frame's mid-sweep stamp, outside one sweep (+-" + std::to_string(kMaxSweepOffset) +
                       " s)");
    }
    cloud.scan.times[k] = static_cast<float>(t);
  }
}

}  // namespace debias::io
