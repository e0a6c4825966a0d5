// Writes a markdown report of keypoint extraction on the KITTI snippets: per sequence the auto
// thresholds, per frame the kept, planar, intensity and ground fractions and the paper's
// features. Usage: bench_cloud_report [output.md]   (stdout without an argument)
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/kitti.hpp"
#include "debias/map/topdown.hpp"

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

// Bird's-eye view, x forward = up, +-40 m: points grey, ground green, planar keypoints red
// (cyan when |n_z| > 0.9), intensity-only keypoints yellow.
void write_bev(const std::string& path, const io::Scan& scan, const cloud::FrameGeometry& g,
               const cloud::KeypointCloud& kp) {
  constexpr int kSize = 500;
  constexpr float kHalf = 40.0F;
  constexpr std::array<std::array<std::uint8_t, 3>, 6> kPalette{
      {{0, 0, 0}, {110, 110, 110}, {0, 90, 0}, {255, 40, 40}, {255, 230, 0}, {0, 220, 255}}};
  map::RgbImage image(kSize, kSize, 0);
  auto put = [&](const Eigen::Vector3f& p, std::size_t c, int radius) {
    const int u = static_cast<int>((kHalf - p.y()) / (2.0F * kHalf) * kSize);
    const int v = static_cast<int>((kHalf - p.x()) / (2.0F * kHalf) * kSize);
    for (int dv = -radius; dv <= radius; ++dv)
      for (int du = -radius; du <= radius; ++du)
        image.set(u + du, v + dv, kPalette[c][0], kPalette[c][1], kPalette[c][2]);
  };
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan.points[i];
    put({p.x, p.y, p.z}, g.ground[i] != 0U ? 2U : 1U, 0);
  }
  for (const auto& k : kp.points) {
    const std::size_t c = k.planar() ? (std::fabs(k.normal.z()) > 0.9F ? 5 : 3) : 4;
    put(k.position, c, 1);
  }
  map::write_png(path, image);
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
     << "Settings: k = " << base.k << " neighbours (range image: " << (2 * base.ring_window + 1) << " rings, +-"
     << base.column_window << " columns, <= " << base.max_neighbour_distance << " m), "
     << "ground: sensor height " << base.ground.sensor_height << " m, max slope " << base.ground.max_slope_deg
     << " deg. Thresholds `auto`: chosen per sequence from frames 0, 2, 4, 6, 8 for a kept fraction of "
     << 100.0 * target
     << " %, a quarter of the budget to the intensity rule (ThresholdOptions::intensity_share = 0.25).\n\n"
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
    if (argc > 1 && (seq == "00" || seq == "01")) {  // two pictures: a town and a highway
      const fs::path dir = fs::path(argv[1]).parent_path();
      const std::string name = "bev_" + seq + "_000000.png";
      const io::Scan scan = s.read_scan(0);
      write_bev((dir / name).string(), scan, cloud::compute_geometry(scan, c), cloud::extract_keypoints(scan, c));
      md << "![frame 0 of " << seq << "](" << name << ")  \n"
         << "Frame 0 from above (x forward = up, +-40 m): points grey, ground green, planar keypoints red "
         << "(cyan: |n_z| > 0.9), intensity-only keypoints yellow.\n\n";
    }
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
