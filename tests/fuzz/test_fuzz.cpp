// Bounded random-mutation fuzzing of every input parser: a fixed seed and a fixed count, a few
// seconds each, in the normal and the sanitized build. A mutated input must either parse or be
// rejected with debias::InputError; any other exception fails the test, a crash or an
// out-of-bounds access is caught by the sanitized build.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string_view>
#include <tuple>
#include <typeinfo>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/pointcloud_files.hpp"
#include "debias/io/scan_folder.hpp"
#include "debias/io/tum.hpp"
#include "debias/pipeline/job.hpp"
#include "shared_data.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
namespace fs = std::filesystem;

namespace {

// Byte-level mutations plus tokens that parsers of numbers and YAML trip on.
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(std::string s) {
    const int edits = 1 + static_cast<int>(below(4));
    for (int e = 0; e < edits; ++e) edit(s);
    return s;
  }

 private:
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }

  void edit(std::string& s) {
    static const std::string_view kTokens[] = {"nan",
                                               "inf",
                                               "-inf",
                                               "-",
                                               "1e308",
                                               "1e-320",
                                               "0",
                                               "-1",
                                               "99999999999999999999",
                                               " ",
                                               "\n",
                                               "\t",
                                               ":",
                                               "Tr:",
                                               "{",
                                               "}",
                                               "[",
                                               "]",
                                               "*a",
                                               "&a",
                                               "!!binary",
                                               "~",
                                               "'",
                                               "\"",
                                               std::string_view("\0", 1),
                                               "DATA binary",
                                               "POINTS 1000000000",
                                               "element vertex 99999999",
                                               "end_header\n"};
    const std::size_t at = below(s.size() + 1);
    switch (below(6)) {
      case 0:  // flip a byte
        if (!s.empty()) s[below(s.size())] = static_cast<char>(below(256));
        break;
      case 1:  // insert a token
        s.insert(at, kTokens[below(std::size(kTokens))]);
        break;
      case 2:  // delete a range
        s.erase(at, below(32));
        break;
      case 3:  // duplicate a range
        s.insert(at, s.substr(below(s.size() + 1), below(64)));
        break;
      case 4:  // truncate
        s.resize(below(s.size() + 1));
        break;
      default:  // a random byte run
        for (std::size_t i = below(8); i > 0; --i)
          s.insert(s.begin() + static_cast<long>(at), static_cast<char>(below(256)));
    }
  }

  std::mt19937_64 rng_;
};

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `parse` on `iterations` mutations of `seed_input` written to `file`.
void fuzz(const std::string& seed_input, const fs::path& file, int iterations,
          const std::function<void(const fs::path&)>& parse) {
  Mutator m(20261216);
  int accepted = 0, rejected = 0, slowest = -1;
  double slowest_s = 0;
  for (int i = 0; i < iterations; ++i) {
    write_bytes(file, m.mutate(seed_input));
    const auto t0 = std::chrono::steady_clock::now();
    try {
      parse(file);
      ++accepted;
    } catch (const InputError&) {
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "iteration " << i << ": " << typeid(e).name() << ": " << e.what();
    } catch (...) {
      ADD_FAILURE() << "iteration " << i << ": an exception of unknown type";
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > slowest_s) std::tie(slowest, slowest_s) = std::make_tuple(i, s);
  }
  // Both outcomes occur: the mutations neither all break the input nor all miss the parser.
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, 0);
  std::cout << file.filename().string() << ": " << accepted << " accepted, " << rejected << " rejected, slowest "
            << slowest << " (" << slowest_s << " s)\n";
}

const fs::path kData = fs::path(DEBIAS_DATA_DIR);
const fs::path kSnippet = kData / "kitti-snippets" / "sequences" / "00";

std::string small_scan_bytes() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-30.0F, 30.0F);
  std::string bytes;
  for (int i = 0; i < 200; ++i) {
    const float p[4] = {u(rng), u(rng), u(rng) / 10.0F, 0.5F};
    bytes.append(reinterpret_cast<const char*>(p), sizeof p);
  }
  return bytes;
}

}  // namespace

TEST(Fuzz, ScanBin) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  fuzz(small_scan_bytes(), tmp.path() / "000000.bin", 3000, [](const fs::path& p) { (void)io::read_velodyne_bin(p); });
}

TEST(Fuzz, PointTimes) {
  TempDir tmp;
  const std::string seed(200 * sizeof(float), '\0');
  fuzz(seed, tmp.path() / "times.bin", 2000, [](const fs::path& p) { (void)io::read_point_times(p, 200); });
}

TEST(Fuzz, Poses) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  std::string seed;
  {
    std::ifstream in(kData / "kitti-snippets" / "poses" / "01.txt");
    for (std::string line; std::getline(in, line);) seed += line + "\n";
  }
  fuzz(seed, tmp.path() / "01.txt", 3000, [](const fs::path& p) { (void)io::read_poses(p); });
}

TEST(Fuzz, Calibration) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  fuzz(read_bytes(kSnippet / "calib.txt"), tmp.path() / "calib.txt", 3000,
       [](const fs::path& p) { (void)io::read_calib(p); });
}

TEST(Fuzz, Times) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  fuzz(read_bytes(kSnippet / "times.txt"), tmp.path() / "times.txt", 3000,
       [](const fs::path& p) { (void)io::read_times(p); });
}

TEST(Fuzz, Pcd) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  io::Scan scan;
  const std::string bytes = small_scan_bytes();
  scan.points.resize(bytes.size() / sizeof(io::PointXYZI));
  std::memcpy(scan.points.data(), bytes.data(), bytes.size());
  io::write_pcd(tmp.path() / "seed.pcd", scan);
  fuzz(read_bytes(tmp.path() / "seed.pcd"), tmp.path() / "cloud.pcd", 1500,
       [](const fs::path& p) { (void)io::read_point_cloud_file(p); });
  std::string ascii =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n";
  for (int i = 0; i < 4; ++i) ascii += std::to_string(i) + " 1.5 -2 0.25\n";
  fuzz(ascii, tmp.path() / "ascii.pcd", 1500, [](const fs::path& p) { (void)io::read_point_cloud_file(p); });
}

TEST(Fuzz, Ply) {
  TempDir tmp;
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property float intensity\nend_header\n";
  for (int i = 0; i < 4; ++i) ply += std::to_string(i) + " 1.5 -2 0.25\n";
  fuzz(ply, tmp.path() / "cloud.ply", 1500, [](const fs::path& p) { (void)io::read_point_cloud_file(p); });
}

TEST(Fuzz, PlyWithPointTimes) {
  TempDir tmp;
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty double time\nproperty float z\nproperty float x\n"
      "property float y\nproperty uchar reflectance\nend_header\n";
  for (int i = 0; i < 4; ++i) ply += std::to_string(0.02 * i) + " 1.5 -2 " + std::to_string(i) + " 7\n";
  fuzz(ply, tmp.path() / "cloud.ply", 1500, [](const fs::path& p) {
    io::DecodedCloud c = io::read_point_cloud_fields(p, {});
    if (c.raw_times.empty()) return;
    const io::PointTimeOptions r = io::resolve_point_times({}, c, 0.1, p.string());
    io::convert_point_times(c, r, p.string());
  });
}

TEST(Fuzz, Tum) {
  TempDir tmp;
  const std::string seed =
      "# time tx ty tz qx qy qz qw\n0.0 0 0 0 0 0 0 1\n0.1036 0.05 -0.02 1.0007 0.00127 0.02178 0.00085 "
      "0.99976\n0.2076 0.146 -0.0505 1.9956 0.0035 0.0443 0.0032 0.9990\n";
  fuzz(seed, tmp.path() / "gt.tum", 1500, [](const fs::path& p) {
    (void)io::detect_pose_format(p);
    (void)io::read_tum(p);
  });
}

TEST(Fuzz, ScanFolderTimes) {
  TempDir tmp;
  io::Scan scan;
  scan.points = {{1, 2, 3, 0.5F}};
  for (const char* n : {"a.bin", "b.bin", "c.bin"}) io::write_velodyne_bin(tmp.path() / "scans" / n, scan);
  io::ScanFolderOptions options;
  options.scans = tmp.path() / "scans";
  options.times = tmp.path() / "times.txt";
  fuzz("a.bin 0.0\nb.bin 0.1\nc.bin 0.2\n", *options.times, 1000,
       [&](const fs::path&) { (void)io::ScanFolder("s", options); });
}

TEST(Fuzz, JobYaml) {
  TempDir tmp;
  fuzz(read_bytes(fs::path(DEBIAS_SOURCE_DIR) / "jobs" / "smoke.yaml"), tmp.path() / "job.yaml", 2000,
       [](const fs::path& p) { (void)pipeline::load_job(p); });
}
