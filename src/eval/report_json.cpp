// metrics.json writers; the shape is schemas/report.schema.json.
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "debias/base/text_file.hpp"
#include "debias/eval/report.hpp"
#include "debias/version.hpp"

namespace debias::eval {

using nlohmann::ordered_json;

namespace {

ordered_json number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json per_length_json(const std::vector<LengthMetrics>& per_length) {
  ordered_json a = ordered_json::array();
  for (const LengthMetrics& l : per_length)
    a.push_back({{"length_m", l.length_m},
                 {"segments", l.segments},
                 {"t_err_pct", number(l.t_err_pct)},
                 {"r_err_deg_per_100m", number(l.r_err_deg_per_100m)}});
  return a;
}

ordered_json metrics_json(const Metrics& m, const std::vector<LengthMetrics>& per_length) {
  ordered_json j;
  j["frames"] = m.frames;
  j["segments"] = m.segments;
  j["t_err_pct"] = number(m.t_err_pct);
  j["r_err_deg_per_100m"] = number(m.r_err_deg_per_100m);
  j["rpe_t_cm"] = number(m.rpe_t_cm);
  j["rpe_r_deg"] = number(m.rpe_r_deg);
  j["rpe_pairs"] = m.rpe_pairs;
  if (!per_length.empty()) j["per_length"] = per_length_json(per_length);
  return j;
}

ordered_json header_json(const ReportMeta& meta) {
  ordered_json j;
  j["schema"] = "debias/report";
  j["schema_version"] = 1;
  j["software"] = {{"name", "debias"}, {"version", kVersion}};
  j["title"] = meta.title;
  j["metric"] = {
      {"definition", "KITTI odometry devkit (evaluate_odometry.cpp)"},
      {"lengths_m", meta.options.lengths},
      {"step_size", meta.options.step_size},
      {"float_distances", meta.options.float_distances},
      {"total", "mean over all segments of all sequences (segment-weighted, as the devkit)"},
      {"total_mean_of_sequences", "unweighted mean of per-sequence values"},
      {"units", {{"t_err_pct", "%"}, {"r_err_deg_per_100m", "deg/100m"}, {"rpe_t_cm", "cm"}, {"rpe_r_deg", "deg"}}}};
  ordered_json notes = ordered_json::object();
  for (const auto& [k, v] : meta.notes) notes[k] = v;
  j["notes"] = notes;
  return j;
}

void write_file(const fs::path& path, const ordered_json& j) { base::write_file_atomically(path, j.dump(2) + "\n"); }

}  // namespace

void write_metrics_json(const fs::path& path, const std::vector<SequenceMetrics>& sequences, const Totals& totals,
                        const ReportMeta& meta) {
  ordered_json j = header_json(meta);
  ordered_json seqs = ordered_json::array();
  for (const SequenceMetrics& s : sequences) {
    ordered_json e;
    e["name"] = s.name;
    e["path_length_m"] = s.path_length_m;
    e.update(metrics_json(s.metrics, s.per_length));
    seqs.push_back(e);
  }
  j["sequences"] = seqs;
  j["total"] = metrics_json(totals.pooled, totals.per_length);
  j["total_mean_of_sequences"] = metrics_json(totals.mean_of_sequences, {});
  write_file(path, j);
}

void write_runs_json(const fs::path& path, const std::vector<Run>& runs, const ReportMeta& meta) {
  if (runs.empty()) throw std::invalid_argument("write_runs_json: no runs");
  const auto& first = runs.front().sequences;
  for (const Run& r : runs) {
    if (r.label.empty() || r.label == "name" || r.label == "frames")
      throw std::invalid_argument("write_runs_json: run label '" + r.label + "' is reserved or empty");
    if (r.sequences.size() != first.size())
      throw std::invalid_argument("write_runs_json: run '" + r.label + "' has a different number of sequences");
    for (std::size_t i = 0; i < first.size(); ++i)
      if (r.sequences[i].name != first[i].name)
        throw std::invalid_argument("write_runs_json: run '" + r.label + "' differs in sequence " + first[i].name);
  }
  ordered_json j = header_json(meta);
  j["runs"] = ordered_json::array();
  for (const Run& r : runs) j["runs"].push_back(r.label);
  ordered_json seqs = ordered_json::array();
  for (std::size_t i = 0; i < first.size(); ++i) {
    ordered_json e;
    e["name"] = first[i].name;
    e["frames"] = first[i].metrics.frames;
    for (const Run& r : runs) e[r.label] = metrics_json(r.sequences[i].metrics, r.sequences[i].per_length);
    seqs.push_back(e);
  }
  j["sequences"] = seqs;
  ordered_json total, mean;
  for (const Run& r : runs) {
    total[r.label] = metrics_json(r.totals.pooled, r.totals.per_length);
    mean[r.label] = metrics_json(r.totals.mean_of_sequences, {});
  }
  j["total"] = total;
  j["total_mean_of_sequences"] = mean;
  write_file(path, j);
}

}  // namespace debias::eval
