// metrics.json / metrics.md / SVG writers: contents, the schema's shape, NaN handling.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../../src/eval/svg.hpp"
#include "debias/eval/kitti_metric.hpp"
#include "debias/eval/plots.hpp"
#include "debias/eval/report.hpp"
#include "debias/io/kitti.hpp"
#include "shared_data.hpp"

namespace {

namespace fs = std::filesystem;
using namespace debias::eval;
using debias::geometry::Trajectory;
using nlohmann::json;

const fs::path kData = DEBIAS_DATA_DIR;
const fs::path kRef = kData / "reference-trajectories";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("debias_test_eval_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Runs {
  std::vector<SequenceMetrics> seqs;
  Totals totals;
  Trajectory gt06, res06;
};

const Runs& runs() {
  static const Runs r = [] {
    Runs x;
    x.gt06 = debias::io::read_poses(kRef / "ground_truth_pose_06.txt");
    x.res06 = debias::io::read_poses(kRef / "data_06_pred.txt");
    x.seqs.push_back(evaluate_sequence("06", x.gt06, x.res06));
    // A 10-frame snippet: no 100 m segment, so its segment means are NaN.
    const Trajectory snip = debias::io::read_poses(kData / "kitti-snippets" / "poses" / "00.txt");
    x.seqs.push_back(evaluate_sequence("snippet", snip, snip));
    x.totals = pool(x.seqs);
    return x;
  }();
  return r;
}

// Every metrics object holds the schema's required fields and only fields the schema knows.
void check_against_schema_metrics(const json& m, const json& schema) {
  const json& def = schema["$defs"]["metrics"];
  for (const auto& key : def["required"]) EXPECT_TRUE(m.contains(key.get<std::string>())) << key << " in " << m.dump();
  for (const auto& [key, _] : m.items()) EXPECT_TRUE(def["properties"].contains(key)) << "unknown field " << key;
}

TEST(Report, MetricsJsonHasTheSchemaShapeAndValues) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const fs::path dir = temp_dir("json");
  write_metrics_json(dir / "metrics.json", runs().seqs, runs().totals);
  const json j = json::parse(slurp(dir / "metrics.json"));
  const json schema = json::parse(slurp(fs::path(DEBIAS_SOURCE_DIR) / "schemas" / "report.schema.json"));
  for (const auto& key : schema["required"]) EXPECT_TRUE(j.contains(key.get<std::string>())) << key;
  ASSERT_EQ(j["sequences"].size(), 2u);
  const json& s = j["sequences"][0];
  EXPECT_EQ(s["name"], "06");
  EXPECT_EQ(s["frames"], 1101);
  EXPECT_EQ(s["segments"], 570);
  EXPECT_NEAR(s["t_err_pct"].get<double>(), 0.3373, 5e-5);
  EXPECT_EQ(s["per_length"].size(), 8u);
  EXPECT_TRUE(j["sequences"][1]["t_err_pct"].is_null());  // NaN -> null
  EXPECT_NEAR(j["sequences"][1]["rpe_t_cm"].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(j["total"]["segments"], 570);
  EXPECT_EQ(j["total"]["frames"], 1111);
  // The mean of sequences skips the snippet's NaN: it equals 06 alone.
  EXPECT_DOUBLE_EQ(j["total_mean_of_sequences"]["t_err_pct"].get<double>(), s["t_err_pct"].get<double>());
  for (const auto& seq : j["sequences"]) check_against_schema_metrics(seq, schema);
  check_against_schema_metrics(j["total"], schema);
  check_against_schema_metrics(j["total_mean_of_sequences"], schema);
  EXPECT_FALSE(j.contains("runs"));
  fs::remove_all(dir);
}

TEST(Report, LabelledRunsJson) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const fs::path dir = temp_dir("runs");
  const auto corrected = evaluate_sequence("06", runs().gt06, runs().gt06);
  const debias::eval::Run odom{"odometry", {runs().seqs[0]}, pool({runs().seqs[0]})};
  const debias::eval::Run corr{"corrected", {corrected}, pool({corrected})};
  write_runs_json(dir / "report.json", {odom, corr});
  const json j = json::parse(slurp(dir / "report.json"));
  const json schema = json::parse(slurp(fs::path(DEBIAS_SOURCE_DIR) / "schemas" / "report.schema.json"));
  EXPECT_EQ(j["runs"], json::array({"odometry", "corrected"}));
  const json& s = j["sequences"][0];
  EXPECT_EQ(s["name"], "06");
  EXPECT_EQ(s["frames"], 1101);
  EXPECT_NEAR(s["odometry"]["t_err_pct"].get<double>(), 0.3373, 5e-5);
  EXPECT_NEAR(s["corrected"]["t_err_pct"].get<double>(), 0.0, 1e-9);
  check_against_schema_metrics(s["odometry"], schema);
  check_against_schema_metrics(j["total"]["corrected"], schema);
  EXPECT_THROW(write_runs_json(dir / "bad.json", {debias::eval::Run{"name", {}, {}}}), std::invalid_argument);
  const debias::eval::Run other{"other", {runs().seqs[1]}, {}};
  EXPECT_THROW(write_runs_json(dir / "bad.json", {odom, other}), std::invalid_argument);
  write_runs_md(dir / "report.md", {odom, corr});
  const std::string md = slurp(dir / "report.md");
  EXPECT_NE(md.find("odometry t_err (%)"), std::string::npos);
  EXPECT_NE(md.find("| 06 | 1101 | 0.3373 |"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Report, MarkdownAndTextTable) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const fs::path dir = temp_dir("md");
  ReportMeta meta;
  meta.notes.emplace_back("ground truth", "ground_truth_pose_06.txt");
  write_metrics_md(dir / "metrics.md", runs().seqs, runs().totals, meta);
  const std::string md = slurp(dir / "metrics.md");
  EXPECT_NE(md.find("| 06 | 1101 | 570 | 0.3373 | 0.0808 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| snippet | 10 | 0 | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("total (all segments, devkit)"), std::string::npos);
  EXPECT_NE(md.find("mean of sequences"), std::string::npos);
  EXPECT_NE(md.find("- ground truth: ground_truth_pose_06.txt"), std::string::npos);
  EXPECT_NE(md.find("| 800 |"), std::string::npos);
  const std::string table = format_metrics_table(runs().seqs, runs().totals);
  EXPECT_NE(table.find("0.3373"), std::string::npos) << table;
  fs::remove_all(dir);
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Plots, TrajectoryAndSegmentSvg) {
  DEBIAS_REQUIRE_SHARED_DATA("reference-trajectories");
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const fs::path dir = temp_dir("svg");
  write_trajectory_svg(dir / "t.svg", {{"ground truth", runs().gt06}, {"odometry", runs().res06}, {"a<b", runs().gt06}},
                       "Sequence 06");
  const std::string t = slurp(dir / "t.svg");
  EXPECT_EQ(t.rfind("<svg", 0), 0u);
  EXPECT_NE(t.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(t, "<polyline"), 6u);  // top view and height profile for each trajectory
  EXPECT_NE(t.find("a&lt;b"), std::string::npos);
  EXPECT_EQ(t.find("nan"), std::string::npos);
  write_segment_error_svg(dir / "s.svg", {{"06", runs().seqs[0].per_length}, {"snippet", runs().seqs[1].per_length}},
                          "errors");
  const std::string s = slurp(dir / "s.svg");
  EXPECT_EQ(count(s, "<polyline"), 2u);  // the snippet has no segment to draw
  EXPECT_EQ(s.find("nan"), std::string::npos);
  EXPECT_THROW(write_trajectory_svg(dir / "x.svg", {}, "empty"), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(Plots, NiceTicks) {
  EXPECT_EQ(svg::nice_ticks(0, 800, 8), (std::vector<double>{0, 100, 200, 300, 400, 500, 600, 700, 800}));
  EXPECT_EQ(svg::nice_ticks(-0.13, 0.42, 5), (std::vector<double>{0, 0.2, 0.4}));
  const auto t = svg::nice_ticks(-0.13, 0.42, 6);
  const std::vector<double> expected{-0.1, 0, 0.1, 0.2, 0.3, 0.4};
  ASSERT_EQ(t.size(), expected.size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], expected[i], 1e-12);
  EXPECT_EQ(svg::tick_label(0.2, 0.1), "0.2");
  EXPECT_EQ(svg::tick_label(200, 100), "200");
  EXPECT_EQ(svg::tick_label(0.05, 0.05), "0.05");
}

}  // namespace
