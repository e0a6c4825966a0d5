#include "spd.hpp"

#include <Eigen/Cholesky>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <vector>

#include "parallel_blocks.hpp"

namespace debias::gp::detail {

namespace {
constexpr Eigen::Index kTile = 192;

struct TilePair {
  Eigen::Index i, j;
};
}  // namespace

bool cholesky_in_place(Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  const Eigen::Index nt = (n + kTile - 1) / kTile;
  auto lo = [&](Eigen::Index t) { return t * kTile; };
  auto len = [&](Eigen::Index t) { return std::min(n, (t + 1) * kTile) - t * kTile; };
  for (Eigen::Index k = 0; k < nt; ++k) {
    auto Akk = A.block(lo(k), lo(k), len(k), len(k));
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(Akk);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::Index below = n - lo(k) - len(k);
    if (below == 0) break;
    // Panel: A_ik <- A_ik L_kk^-T, in fixed row blocks.
    for_blocks(below, kTile, [&](std::ptrdiff_t r0, std::ptrdiff_t r1) {
      auto P = A.block(lo(k) + len(k) + r0, lo(k), r1 - r0, len(k));
      Akk.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(P);
    });
    // Trailing update of the lower tiles: A_ij -= A_ik A_jk^T.
    std::vector<TilePair> tiles;
    for (Eigen::Index j = k + 1; j < nt; ++j)
      for (Eigen::Index i = j; i < nt; ++i) tiles.push_back({i, j});
    tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t t) {
      const auto [i, j] = tiles[t];
      auto Aij = A.block(lo(i), lo(j), len(i), len(j));
      const auto Lik = A.block(lo(i), lo(k), len(i), len(k));
      const auto Ljk = A.block(lo(j), lo(k), len(j), len(k));
      Aij.noalias() -= Lik * Ljk.transpose();
    });
  }
  return true;
}

Eigen::MatrixXd spd_inverse_from_cholesky(const Eigen::MatrixXd& L) {
  const Eigen::Index n = L.rows();
  const Eigen::Index nt = (n + kTile - 1) / kTile;
  auto lo = [&](Eigen::Index t) { return t * kTile; };
  auto len = [&](Eigen::Index t) { return std::min(n, (t + 1) * kTile) - t * kTile; };
  // Z = L^-1 is lower triangular; its column tile t only has rows >= lo(t).
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, n);
  tbb::parallel_for(Eigen::Index{0}, nt, [&](Eigen::Index t) {
    const Eigen::Index r = n - lo(t);
    auto Zt = Z.block(lo(t), lo(t), r, len(t));
    Zt.topRows(len(t)).setIdentity();
    L.bottomRightCorner(r, r).triangularView<Eigen::Lower>().solveInPlace(Zt);
  });
  // K^-1 = Z^T Z; tile (i, j), i >= j, only needs rows >= lo(i) of both column tiles.
  Eigen::MatrixXd Kinv(n, n);
  std::vector<TilePair> tiles;
  for (Eigen::Index j = 0; j < nt; ++j)
    for (Eigen::Index i = j; i < nt; ++i) tiles.push_back({i, j});
  tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t t) {
    const auto [i, j] = tiles[t];
    const Eigen::Index r = n - lo(i);
    Kinv.block(lo(i), lo(j), len(i), len(j)).noalias() =
        Z.block(lo(i), lo(i), r, len(i)).transpose() * Z.block(lo(i), lo(j), r, len(j));
  });
  Kinv.triangularView<Eigen::StrictlyUpper>() = Kinv.transpose();
  return Kinv;
}

double half_log_det(const Eigen::MatrixXd& L) { return L.diagonal().array().log().sum(); }

}  // namespace debias::gp::detail
