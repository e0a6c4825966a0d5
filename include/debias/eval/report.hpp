#pragma once
// Reports of the KITTI metric: metrics.json (shape in schemas/report.schema.json), metrics.md,
// and a plain-text table for stdout. Two shapes share one metrics object:
//  - a single run:  sequences[i] = {name, frames, segments, t_err_pct, ...}, total, total_mean_of_sequences
//  - labelled runs (the pipeline's before/after report):
//       sequences[i] = {name, frames, "<label>": {metrics}, ...}, total = {"<label>": {metrics}, ...}
// NaN (no segment long enough, e.g. a 10-frame snippet) is written as null.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "debias/eval/kitti_metric.hpp"

namespace debias::eval {

namespace fs = std::filesystem;

/// What a report says about how it was made (free-form key/value notes, e.g. the ground-truth
/// frame, the files compared, whether the vertical-angle correction was on).
struct ReportMeta {
  std::string title = "KITTI odometry metric";
  std::vector<std::pair<std::string, std::string>> notes;
  MetricOptions options;  ///< the metric parameters used
};

/// One labelled evaluation over several sequences (e.g. "odometry", "corrected").
struct Run {
  std::string label;
  std::vector<SequenceMetrics> sequences;
  Totals totals;
};

/// metrics.json of a single run. Throws std::runtime_error when the file cannot be written.
void write_metrics_json(const fs::path& path, const std::vector<SequenceMetrics>& sequences, const Totals& totals,
                        const ReportMeta& meta = {});
/// metrics.md of a single run: one table of sequences and totals, one of errors per length.
void write_metrics_md(const fs::path& path, const std::vector<SequenceMetrics>& sequences, const Totals& totals,
                      const ReportMeta& meta = {});
/// The same table as plain aligned text (what `debias evaluate` prints).
std::string format_metrics_table(const std::vector<SequenceMetrics>& sequences, const Totals& totals);

/// JSON and markdown of several labelled runs over the same sequences (in the same order).
/// Throws std::invalid_argument when the runs do not cover the same sequences.
void write_runs_json(const fs::path& path, const std::vector<Run>& runs, const ReportMeta& meta = {});
void write_runs_md(const fs::path& path, const std::vector<Run>& runs, const ReportMeta& meta = {});

}  // namespace debias::eval
