// Writes a markdown report of keypoint extraction on the KITTI snippets: per sequence the auto
// thresholds, per frame the kept, planar, intensity and ground fractions and the paper's
// features. Usage: bench_cloud_report [output.md]   (stdout without an argument)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/kitti.hpp"

namespace {

using namespace debias;
namespace fs = std::filesystem;

std::string fmt_vec(const Eigen::VectorXd& v, int precision) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? " " : "") << v(i);
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path root = fs::path(DEBIAS_DATA_DIR) / "kitti-snippets";
  std::ostringstream md;
  const double target = 0.05;
  cloud::ExtractionConfig base;
  md << "# Keypoint extraction on the KITTI snippets\n\n"
     << "Written by `bench_cloud_report` (bench/cloud_report.cpp) from `../shared/data/kitti-snippets` "
     << "(first 10 frames of KITTI odometry 00-05, HDL-64E, motion-compensated, no per-point times). "
     << "Vertical-angle correction: off.\n\n"
     << "Settings: k = " << base.k << " neighbours (range image: " << (2 * base.ring_window + 1)
     << " rings, +-" << base.column_window << " columns, <= " << base.max_neighbour_distance << " m), "
     << "ground: sensor height " << base.ground.sensor_height << " m, max slope " << base.ground.max_slope_deg
     << " deg. Thresholds `auto`: chosen per sequence from frames 0, 2, 4, 6, 8 for a kept fraction of "
     << 100.0 * target << " %, a quarter of the budget to the intensity rule (ThresholdOptions::intensity_share = 0.25).\n\n"
     << "Columns: kept = keypoints M / scan points; planar = planar keypoints P / M; bright = intensity keypoints / M; "
     << "ground = ground points / scan points; normals3 = (1/M) sum_P (|n_x|, |n_y|, |n_z|); "
     << "az16 = azimuth16 (planar keypoints with |n_z| > 0.9 per 22.5 deg slice, / M, x 1000); "
     << "deg = Zhang degeneracy factor (smallest eigenvalue of the scaled information matrix).\n\n";
  double all_kept = 0, all_points = 0;
  for (const std::string seq : {"00", "01", "02", "03", "04", "05"}) {
    const io::KittiSequence s(root, seq);
    std::vector<io::Scan> sample;
    for (std::size_t f = 0; f < s.size(); f += 2) sample.push_back(s.read_scan(f));
    cloud::ExtractionConfig c = base;
    c.set_thresholds(cloud::choose_thresholds(sample, target, c));
    md << "## Sequence " << seq << "\n\n"
       << "eps_I = " << c.eps_intensity << " m^2, eps_p = " << c.eps_planarity << "\n\n"
       << "| frame | points | kept % | planar % | bright % | ground % | normals3 | az16 x 1000 | deg |\n"
       << "|---:|---:|---:|---:|---:|---:|---|---|---:|\n";
    double kept = 0, points = 0;
    for (std::size_t f = 0; f < s.size(); ++f) {
      const io::Scan scan = s.read_scan(f);
      const auto kp = cloud::extract_keypoints(scan, c);
      const auto counts = features::compute_feature("counts4", kp);
      char line[512];
      std::snprintf(line, sizeof line, "| %zu | %zu | %.2f | %.1f | %.1f | %.1f | %s | %s | %.4f |\n", f, scan.size(),
                    100.0 * counts(0), 100.0 * counts(1), 100.0 * counts(2), 100.0 * counts(3),
                    fmt_vec(features::compute_feature("normals3", kp), 3).c_str(),
                    fmt_vec(1000.0 * features::compute_feature("azimuth16", kp), 0).c_str(),
                    features::compute_feature("degeneracy3", kp)(0));
      md << line;
      kept += static_cast<double>(kp.size());
      points += static_cast<double>(scan.size());
    }
    md << "\nKept over the sequence: " << 100.0 * kept / points << " %\n\n";
    all_kept += kept;
    all_points += points;
  }
  md << "## All sequences\n\nKept over all 60 frames: " << 100.0 * all_kept / all_points << " % (target "
     << 100.0 * target << " %)\n\n## Feature registry\n\n| name | dim | description |\n|---|---:|---|\n";
  for (const auto& spec : features::feature_registry().specs()) {
    md << "| " << spec.name << " | " << spec.dimension << " | " << spec.description << " |\n";
  }
  if (argc > 1) {
    std::ofstream(argv[1]) << md.str();
  } else {
    std::cout << md.str();
  }
  return 0;
}
