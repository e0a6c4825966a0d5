// GP accuracy and speed on realistic data: the leave-one-sequence-out CV of a pipeline store
// (default: the simulated KITTI store results/sim-kitti-short/store, 11 sequences, 6,161 frames
// with errors), with the job's inputs per DOF: z <- normals3, roll <- azimuth16, pitch <- normals3.
// Each fold trains on the other 10 sequences (~5,600 frames) and scores the held-out one.
// Counters per DOF: held-out RMSE and NLPD (raw units: m, rad) of the GP, and of the "prior"
// predictor (training mean and variance) for scale. The store is opened read-only.
// Usage: bench_gp_cv_store --store=<dir with 00.h5 .. 10.h5> [Google Benchmark flags]
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "debias/gp/model.hpp"
#include "debias/io/store.hpp"

namespace gp = debias::gp;

namespace {

struct Dof {
  const char* name;
  int column;  // in errors/xi: [rho; phi], z = 2, roll = 3, pitch = 4
  const char* feature;
};
constexpr Dof kDofs[] = {{"z", 2, "normals3"}, {"roll", 3, "azimuth16"}, {"pitch", 4, "normals3"}};

struct Sequence {
  std::vector<Eigen::MatrixXd> X;  // per DOF
  Eigen::MatrixXd xi;
};

std::string g_store;  // --store
std::vector<Sequence> g_data;

const std::vector<Sequence>& data() {
  if (!g_data.empty() || g_store.empty()) return g_data;
  for (int s = 0;; ++s) {
    char name[16];
    std::snprintf(name, sizeof name, "%02d.h5", s);
    const auto path = std::filesystem::path(g_store) / name;
    if (!std::filesystem::exists(path)) break;
    const debias::io::H5Store store(path, debias::io::H5Store::Mode::kRead);
    Sequence seq;
    seq.xi = store.read_matrix("errors/xi");
    for (const Dof& d : kDofs) {
      const Eigen::MatrixXd all = store.read_matrix(std::string("extract/features/") + d.feature);
      seq.X.push_back(all.bottomRows(seq.xi.rows()));  // row i of xi is frame kappa + i
    }
    g_data.push_back(std::move(seq));
  }
  return g_data;
}

struct Score {
  double rmse = 0, nlpd = 0, rmse0 = 0, nlpd0 = 0, seconds = 0;
};

double nlpd(const Eigen::ArrayXd& r, const Eigen::ArrayXd& v) {
  return (0.5 * (2.0 * std::numbers::pi * v).log() + 0.5 * r.square() / v).mean();
}

Score run_fold(const std::vector<Sequence>& seqs, int fold, int dof, const gp::GpConfig& cfg) {
  Eigen::Index n = 0;
  for (int s = 0; s < static_cast<int>(seqs.size()); ++s)
    if (s != fold) n += seqs[static_cast<std::size_t>(s)].xi.rows();
  const Eigen::Index D = seqs[0].X[static_cast<std::size_t>(dof)].cols();
  Eigen::MatrixXd X(n, D);
  Eigen::VectorXd y(n);
  Eigen::Index at = 0;
  for (int s = 0; s < static_cast<int>(seqs.size()); ++s) {
    if (s == fold) continue;
    const Sequence& q = seqs[static_cast<std::size_t>(s)];
    X.middleRows(at, q.xi.rows()) = q.X[static_cast<std::size_t>(dof)];
    y.segment(at, q.xi.rows()) = q.xi.col(kDofs[dof].column);
    at += q.xi.rows();
  }
  const Sequence& test = seqs[static_cast<std::size_t>(fold)];
  const Eigen::VectorXd yt = test.xi.col(kDofs[dof].column);

  const auto t0 = std::chrono::steady_clock::now();
  const gp::GpModel m = gp::fit_gp(X, y, cfg);
  Eigen::VectorXd mu, var;
  m.predict(test.X[static_cast<std::size_t>(dof)], mu, var);
  Score sc;
  sc.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Eigen::ArrayXd r = (yt - mu).array();
  sc.rmse = std::sqrt(r.square().mean());
  sc.nlpd = nlpd(r, var.array() + m.noise_variance());
  const double mean = y.mean(), v0 = (y.array() - mean).square().mean();
  const Eigen::ArrayXd r0 = yt.array() - mean;
  sc.rmse0 = std::sqrt(r0.square().mean());
  sc.nlpd0 = nlpd(r0, Eigen::ArrayXd::Constant(r0.size(), v0));
  return sc;
}

// range(0) = m (Vfe) or subset size (SubsetOfData); range(1) = fold stride (1: all 11 folds).
template <gp::Method method>
void BM_StoreCv(benchmark::State& state) {
  const auto& seqs = data();
  if (seqs.size() < 2) {
    state.SkipWithError("no store: pass --store=<dir with 00.h5 ..>");
    return;
  }
  gp::GpConfig cfg;
  cfg.method = method;
  if (method == gp::Method::Vfe) cfg.inducing_points = static_cast<int>(state.range(0));
  if (method == gp::Method::SubsetOfData) {
    cfg.subset_size = static_cast<int>(state.range(0));
    cfg.restarts = 1;  // MATLAB fitrgp: one start
  }
  std::vector<std::pair<int, int>> tasks;
  for (int f = 0; f < static_cast<int>(seqs.size()); f += static_cast<int>(state.range(1)))
    for (int d = 0; d < 3; ++d) tasks.emplace_back(f, d);
  std::vector<Score> scores(tasks.size());
  for (auto _ : state) {
    tbb::parallel_for(std::size_t{0}, tasks.size(),
                      [&](std::size_t t) { scores[t] = run_fold(seqs, tasks[t].first, tasks[t].second, cfg); });
  }
  double seconds = 0;
  for (int d = 0; d < 3; ++d) {
    Score mean;
    double count = 0;
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      if (tasks[t].second != d) continue;
      mean.rmse += scores[t].rmse;
      mean.nlpd += scores[t].nlpd;
      mean.rmse0 += scores[t].rmse0;
      mean.nlpd0 += scores[t].nlpd0;
      seconds += scores[t].seconds;
      count += 1;
    }
    const std::string n = kDofs[d].name;
    state.counters["rmse_" + n] = mean.rmse / count;
    state.counters["nlpd_" + n] = mean.nlpd / count;
    state.counters["rmse0_" + n] = mean.rmse0 / count;
    state.counters["nlpd0_" + n] = mean.nlpd0 / count;
  }
  state.counters["fits"] = static_cast<double>(tasks.size());
  state.counters["fit_s"] = seconds / static_cast<double>(tasks.size());
}
BENCHMARK_TEMPLATE(BM_StoreCv, gp::Method::Vfe)
    ->ArgsProduct({{32, 64, 128, 256}, {1, 5}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK_TEMPLATE(BM_StoreCv, gp::Method::SubsetOfData)
    ->ArgsProduct({{500, 1000, 2000}, {1, 5}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const char* flag = "--store=";
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) {
      g_store = argv[i] + std::strlen(flag);
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
