#include "spd.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <vector>

#include "debias/base/for_blocks.hpp"
#include "dense_kernels.hpp"

namespace debias::gp::detail {

namespace {
constexpr Eigen::Index kTile = 256;

struct TilePair {
  Eigen::Index i, j;
};
}  // namespace

bool cholesky_in_place(Eigen::MatrixXd& A) {
  const DenseKernels& k = dense();
  const Eigen::Index n = A.rows();
  const Eigen::Index nt = (n + kTile - 1) / kTile;
  auto lo = [&](Eigen::Index t) { return t * kTile; };
  auto len = [&](Eigen::Index t) { return std::min(n, (t + 1) * kTile) - t * kTile; };
  auto at = [&](Eigen::Index i, Eigen::Index j) { return &A(i, j); };
  for (Eigen::Index p = 0; p < nt; ++p) {
    if (!k.potrf_lower(len(p), at(lo(p), lo(p)), n)) return false;
    const Eigen::Index below = n - lo(p) - len(p);
    if (below == 0) break;
    // Panel: A_ip <- A_ip L_pp^-T, in fixed row blocks.
    base::for_blocks(below, kTile, [&](std::ptrdiff_t r0, std::ptrdiff_t r1) {
      k.trsm_lower(false, true, r1 - r0, len(p), at(lo(p), lo(p)), n, at(lo(p) + len(p) + r0, lo(p)), n);
    });
    // Trailing update of the lower tiles: A_ij -= A_ip A_jp^T (diagonal tiles: lower half only).
    std::vector<TilePair> tiles;
    for (Eigen::Index j = p + 1; j < nt; ++j)
      for (Eigen::Index i = j; i < nt; ++i) tiles.push_back({i, j});
    tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t t) {
      const auto [i, j] = tiles[t];
      if (i == j) {
        k.syrk_lower(len(i), len(p), -1.0, at(lo(i), lo(p)), n, at(lo(i), lo(i)), n);
      } else {
        k.gemm(false, true, len(i), len(j), len(p), -1.0, at(lo(i), lo(p)), n, at(lo(j), lo(p)), n, 1.0,
               at(lo(i), lo(j)), n);
      }
    });
  }
  return true;
}

Eigen::MatrixXd spd_inverse_from_cholesky(const Eigen::MatrixXd& L) {
  Eigen::MatrixXd Z, Kinv;
  spd_inverse_from_cholesky(L, Z, Kinv);
  return Kinv;
}

void spd_inverse_from_cholesky(const Eigen::MatrixXd& L, Eigen::MatrixXd& Z, Eigen::MatrixXd& Kinv) {
  const DenseKernels& k = dense();
  const Eigen::Index n = L.rows();
  const Eigen::Index nt = (n + kTile - 1) / kTile;
  auto lo = [&](Eigen::Index t) { return t * kTile; };
  auto len = [&](Eigen::Index t) { return std::min(n, (t + 1) * kTile) - t * kTile; };
  // Z = L^-1 is lower triangular; its column tile t only has rows >= lo(t), and nothing above
  // them is ever read, so only those rows are set (the solve keeps the diagonal tiles' upper zeros).
  Z.resize(n, n);
  tbb::parallel_for(Eigen::Index{0}, nt, [&](Eigen::Index t) {
    const Eigen::Index r = n - lo(t);
    Z.block(lo(t), lo(t), r, len(t)).setIdentity();  // right-hand side [I; 0]
    k.trsm_lower(true, false, r, len(t), &L(lo(t), lo(t)), n, &Z(lo(t), lo(t)), n);
  });
  // K^-1 = Z^T Z; tile (i, j), i >= j, only needs rows >= lo(i) of both column tiles.
  Kinv.resize(n, n);
  std::vector<TilePair> tiles;
  for (Eigen::Index j = 0; j < nt; ++j)
    for (Eigen::Index i = j; i < nt; ++i) tiles.push_back({i, j});
  tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t t) {
    const auto [i, j] = tiles[t];
    k.gemm(true, false, len(i), len(j), n - lo(i), 1.0, &Z(lo(i), lo(i)), n, &Z(lo(i), lo(j)), n, 0.0,
           &Kinv(lo(i), lo(j)), n);
  });
  Kinv.triangularView<Eigen::StrictlyUpper>() = Kinv.transpose();
}

double half_log_det(const Eigen::MatrixXd& L) { return L.diagonal().array().log().sum(); }

}  // namespace debias::gp::detail
