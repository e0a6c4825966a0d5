// metrics.md and the stdout table.
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "debias/base/text_file.hpp"
#include "debias/eval/report.hpp"
#include "debias/version.hpp"

namespace debias::eval {

namespace {

std::string num(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "–"; }

struct Row {
  std::string name;
  const Metrics* m;
};

std::vector<Row> rows_of(const std::vector<SequenceMetrics>& sequences, const Totals& totals) {
  std::vector<Row> rows;
  for (const SequenceMetrics& s : sequences) rows.push_back({s.name, &s.metrics});
  rows.push_back({"total (all segments, devkit)", &totals.pooled});
  rows.push_back({"mean of sequences", &totals.mean_of_sequences});
  return rows;
}

std::string md_row(const std::string& name, const Metrics& m) {
  return fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", name, m.frames, m.segments, num(m.t_err_pct, 4),
                     num(m.r_err_deg_per_100m, 4), num(m.rpe_t_cm, 3), num(m.rpe_r_deg, 4));
}

const char* kMdHeader =
    "| sequence | frames | segments | t_err (%) | r_err (deg/100 m) | RPE₁ t (cm) | RPE₁ r (deg) |\n"
    "|---|---:|---:|---:|---:|---:|---:|\n";

std::string md_preamble(const ReportMeta& meta) {
  std::string s = fmt::format("# {}\n\n", meta.title);
  s += fmt::format(
      "KITTI odometry metric as the official devkit: segments of {} m starting every {} frames, path length "
      "from the ground truth {}, t_err in %, r_err in deg/100 m. *total* is the devkit's "
      "(mean over all segments of all sequences); *mean of sequences* is the unweighted mean of the rows "
      "above. RPE₁: mean one-frame relative pose error. Written by debias {}.\n\n",
      fmt::join(meta.options.lengths, ", "), meta.options.step_size,
      meta.options.float_distances ? "accumulated in single precision as the devkit does"
                                   : "accumulated in double precision (not the devkit's float)",
      kVersion);
  for (const auto& [k, v] : meta.notes) s += fmt::format("- {}: {}\n", k, v);
  if (!meta.notes.empty()) s += "\n";
  return s;
}

std::string md_per_length(const std::vector<std::pair<std::string, const std::vector<LengthMetrics>*>>& cols) {
  if (cols.empty() || cols.front().second->empty()) return {};
  std::string s = "## Errors per segment length (all segments)\n\n| length (m) |";
  std::string sep = "|---:|";
  for (const auto& [label, _] : cols) {
    s += fmt::format(" {0} segments | {0} t_err (%) | {0} r_err (deg/100 m) |", label);
    sep += "---:|---:|---:|";
  }
  s += "\n" + sep + "\n";
  for (std::size_t i = 0; i < cols.front().second->size(); ++i) {
    s += fmt::format("| {:g} |", (*cols.front().second)[i].length_m);
    for (const auto& [_, pl] : cols) {
      const LengthMetrics& l = (*pl)[i];
      s += fmt::format(" {} | {} | {} |", l.segments, num(l.t_err_pct, 4), num(l.r_err_deg_per_100m, 4));
    }
    s += "\n";
  }
  return s;
}

void write_text(const fs::path& path, const std::string& text) { base::write_file_atomically(path, text); }

}  // namespace

void write_metrics_md(const fs::path& path, const std::vector<SequenceMetrics>& sequences, const Totals& totals,
                      const ReportMeta& meta) {
  std::string s = md_preamble(meta) + kMdHeader;
  for (const Row& r : rows_of(sequences, totals)) s += md_row(r.name, *r.m);
  s += "\n";
  s += md_per_length({{"", &totals.per_length}});
  write_text(path, s);
}

void write_runs_md(const fs::path& path, const std::vector<Run>& runs, const ReportMeta& meta) {
  if (runs.empty()) throw std::invalid_argument("write_runs_md: no runs");
  std::string s = md_preamble(meta);
  s += "| sequence | frames |";
  std::string sep = "|---|---:|";
  for (const Run& r : runs) {
    s += fmt::format(" {0} t_err (%) | {0} r_err (deg/100 m) | {0} RPE₁ t (cm) |", r.label);
    sep += "---:|---:|---:|";
  }
  s += "\n" + sep + "\n";
  auto row = [&](const std::string& name, std::size_t frames, auto metric_of) {
    s += fmt::format("| {} | {} |", name, frames);
    for (const Run& r : runs) {
      const Metrics& m = metric_of(r);
      s += fmt::format(" {} | {} | {} |", num(m.t_err_pct, 4), num(m.r_err_deg_per_100m, 4), num(m.rpe_t_cm, 3));
    }
    s += "\n";
  };
  const Run& first = runs.front();
  for (std::size_t i = 0; i < first.sequences.size(); ++i) {
    if (runs.size() > 1)
      for (const Run& r : runs)
        if (r.sequences.size() != first.sequences.size() || r.sequences[i].name != first.sequences[i].name)
          throw std::invalid_argument("write_runs_md: run '" + r.label + "' covers other sequences");
    row(first.sequences[i].name, first.sequences[i].metrics.frames,
        [i](const Run& r) -> const Metrics& { return r.sequences[i].metrics; });
  }
  row("total (all segments, devkit)", first.totals.pooled.frames,
      [](const Run& r) -> const Metrics& { return r.totals.pooled; });
  row("mean of sequences", first.totals.pooled.frames,
      [](const Run& r) -> const Metrics& { return r.totals.mean_of_sequences; });
  std::vector<std::pair<std::string, const std::vector<LengthMetrics>*>> cols;
  for (const Run& r : runs) cols.emplace_back(r.label, &r.totals.per_length);
  s += "\n";
  s += md_per_length(cols);
  write_text(path, s);
}

std::string format_metrics_table(const std::vector<SequenceMetrics>& sequences, const Totals& totals) {
  std::string s = fmt::format("{:<30} {:>7} {:>8} {:>10} {:>14} {:>10} {:>10}\n", "sequence", "frames", "segments",
                              "t_err(%)", "r_err(deg/100m)", "rpe_t(cm)", "rpe_r(deg)");
  for (const Row& r : rows_of(sequences, totals))
    s += fmt::format("{:<30} {:>7} {:>8} {:>10} {:>14} {:>10} {:>10}\n", r.name, r.m->frames, r.m->segments,
                     num(r.m->t_err_pct, 4), num(r.m->r_err_deg_per_100m, 4), num(r.m->rpe_t_cm, 3),
                     num(r.m->rpe_r_deg, 4));
  return s;
}

}  // namespace debias::eval
