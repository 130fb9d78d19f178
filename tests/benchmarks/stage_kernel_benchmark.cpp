// The Riccati recursion's stage kernels at the reference case's sizes, each with Eigen's
// dynamic-size matrices (what RiccatiKkt uses) and with sizes fixed at compile time (issue 21's
// "fixed-size kernels"): the 24x24 collocation block's LU and its solve for the 14 kept columns
// (8 states, 5 controls, a slack), the condensed stage Hessian E_y' (H T) (14x24 by 24x14), and
// the Riccati products P A (8x8 by 8x8) and B' (P B) (6x8 by 8x6). docs/benchmarks.md
// ("Session 28") reads them: whether fixing the sizes would buy anything in this build.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

namespace {

constexpr int kState = 8, kCollocation = 24, kKept = 14, kFree = 6;

// A well-conditioned block like the collocation Jacobian: a dominant diagonal plus noise.
template <typename Matrix>
Matrix collocation_block(int rows, int cols) {
  Matrix m = Matrix::Random(rows, cols);
  for (int i = 0; i < std::min(rows, cols); ++i) m(i, i) += 5.0;
  return m;
}

template <typename Square, typename Columns>
void collocation_lu_and_solve(benchmark::State& state) {
  Square g = collocation_block<Square>(kCollocation, kCollocation);
  const Columns kept = Columns::Random(kCollocation, kKept);
  Columns ey(kCollocation, kKept);
  Eigen::PartialPivLU<Square> lu(kCollocation);
  for (auto _ : state) {
    g(0, 0) += 1e-12;  // a new matrix each time, as in the solver
    lu.compute(g);
    ey = lu.solve(kept);
    benchmark::DoNotOptimize(ey.data());
    benchmark::ClobberMemory();
  }
}
void BM_StageCollocationLuAndSolveDynamic(benchmark::State& state) {
  collocation_lu_and_solve<Eigen::MatrixXd, Eigen::MatrixXd>(state);
}
void BM_StageCollocationLuAndSolveFixed(benchmark::State& state) {
  collocation_lu_and_solve<Eigen::Matrix<double, kCollocation, kCollocation>, Eigen::Matrix<double, kCollocation, kKept>>(state);
}
BENCHMARK(BM_StageCollocationLuAndSolveDynamic)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_StageCollocationLuAndSolveFixed)->Unit(benchmark::kNanosecond);

template <typename Tall, typename Square>
void condensed_hessian(benchmark::State& state) {
  Tall ey = Tall::Random(kCollocation, kKept);
  const Tall ht = Tall::Random(kCollocation, kKept);
  Square reduced = Square::Random(kKept, kKept);
  for (auto _ : state) {
    ey(0, 0) += 1e-12;
    reduced.noalias() -= ey.transpose() * ht;
    benchmark::DoNotOptimize(reduced.data());
    benchmark::ClobberMemory();
  }
}
void BM_StageCondensedHessianDynamic(benchmark::State& state) {
  condensed_hessian<Eigen::MatrixXd, Eigen::MatrixXd>(state);
}
void BM_StageCondensedHessianFixed(benchmark::State& state) {
  condensed_hessian<Eigen::Matrix<double, kCollocation, kKept>, Eigen::Matrix<double, kKept, kKept>>(state);
}
BENCHMARK(BM_StageCondensedHessianDynamic)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_StageCondensedHessianFixed)->Unit(benchmark::kNanosecond);

template <typename StateSquare, typename StateByFree, typename FreeSquare>
void riccati_products(benchmark::State& state) {
  StateSquare p = StateSquare::Random(kState, kState), pa(kState, kState);
  const StateSquare a = StateSquare::Random(kState, kState);
  const StateByFree b = StateByFree::Random(kState, kFree);
  StateByFree pb(kState, kFree);
  FreeSquare r = FreeSquare::Random(kFree, kFree);
  for (auto _ : state) {
    p(0, 0) += 1e-12;
    pa.noalias() = p * a;
    pb.noalias() = p * b;
    r.noalias() += b.transpose() * pb;
    benchmark::DoNotOptimize(pa.data());
    benchmark::DoNotOptimize(r.data());
    benchmark::ClobberMemory();
  }
}
void BM_StageRiccatiProductsDynamic(benchmark::State& state) {
  riccati_products<Eigen::MatrixXd, Eigen::MatrixXd, Eigen::MatrixXd>(state);
}
void BM_StageRiccatiProductsFixed(benchmark::State& state) {
  riccati_products<Eigen::Matrix<double, kState, kState>, Eigen::Matrix<double, kState, kFree>,
                   Eigen::Matrix<double, kFree, kFree>>(state);
}
BENCHMARK(BM_StageRiccatiProductsDynamic)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_StageRiccatiProductsFixed)->Unit(benchmark::kNanosecond);

}  // namespace
