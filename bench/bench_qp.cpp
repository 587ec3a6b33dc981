// Per-solve time of QpSolver on trunk-controller QPs (eq. 2 of the paper), 2 and 4 stance feet:
//  - Cold/Random: 1000 unrelated random problems, cold start.
//  - Cold/Gait, Warm/Gait: a 1 kHz sequence with slowly varying data, as in the controller.
//  - Alglib/Random, Alglib/Gait: ALGLIB minqp DENSE-AUL on the same inputs (the reference used by
//    tests/test_qp.cpp), built only when the target links ALGLIB (SAG_BENCH_WITH_ALGLIB).
// Each solve is timed on its own; counters p50_us / p99_us / max_us are the median, 99th
// percentile and maximum of those times (two steady_clock reads, ~40 ns, included), iters the
// mean active-set changes per solve.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "robot/locomotion/qp_solver.h"
#include "support/trunk_qp_problems.h"

#ifdef SAG_BENCH_WITH_ALGLIB
#include "optimization.h"
#endif

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using sag::locomotion::QpSolver;
using sag::locomotion::QpStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kProblems = 1000;

using Problem = sag::test::TrunkQp;
using sag::test::assemble;
using sag::test::makeTrunkQp;
using sag::skew;

const std::vector<Problem>& randomSet(int feet) {
  static std::vector<Problem> sets[5];
  if (sets[feet].empty()) {
    std::mt19937 rng(1000 + feet);
    for (int k = 0; k < kProblems; ++k) sets[feet].push_back(makeTrunkQp(rng, feet));
  }
  return sets[feet];
}

// One second of a 1 kHz gait: the wrench sweeps through the friction and normal-force limits,
// the lever arms sway. Periodic, so cycling over it has no jump.
const std::vector<Problem>& gaitSet(int feet) {
  static std::vector<Problem> sets[5];
  if (sets[feet].empty()) {
    std::mt19937 rng(2000 + feet);
    const Problem base = makeTrunkQp(rng, feet);
    for (int k = 0; k < kProblems; ++k) {
      Problem p = base;
      const double w = 2 * M_PI * k / kProblems;
      const double fz = 1373.0 * (1.0 + 0.4 * std::sin(w));
      p.W << 0.45 * fz * std::sin(2 * w), 0.35 * fz * std::cos(3 * w), fz, 100 * std::sin(w),
          150 * std::cos(2 * w), 50 * std::sin(w);
      for (int f = 0; f < feet; ++f)
        p.A.block<3, 3>(3, 3 * f) += skew(Eigen::Vector3d(0.05 * std::sin(w + f), 0.0, 0.0));
      assemble(p);
      sets[feet].push_back(p);
    }
  }
  return sets[feet];
}

using Clock = std::chrono::steady_clock;

void reportPercentiles(benchmark::State& state, std::vector<double>& ns) {
  if (ns.empty()) return;
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) { return ns[static_cast<size_t>(q * (ns.size() - 1))] * 1e-3; };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = ns.back() * 1e-3;
}

void runOurs(benchmark::State& state, const std::vector<Problem>& problems, bool warm) {
  QpSolver solver(12, 20);
  VectorXd x(problems.front().H.rows());
  std::vector<double> ns;
  ns.reserve(state.max_iterations);
  long iterations = 0, failures = 0;
  size_t i = 0;
  for (auto _ : state) {
    const Problem& p = problems[i++ % problems.size()];
    const auto t0 = Clock::now();
    const auto r = solver.solve(p.H, p.g, p.C, p.lb, p.ub, x, warm);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(x.data());
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    iterations += r.iterations;
    failures += r.status != QpStatus::Optimal;
  }
  reportPercentiles(state, ns);
  state.counters["iters"] = static_cast<double>(iterations) / std::max<size_t>(i, 1);
  if (failures) state.SetLabel("NOT OPTIMAL: " + std::to_string(failures));
}

void BM_QpCold_Random(benchmark::State& state) {
  runOurs(state, randomSet(static_cast<int>(state.range(0))), false);
}
void BM_QpCold_Gait(benchmark::State& state) {
  runOurs(state, gaitSet(static_cast<int>(state.range(0))), false);
}
void BM_QpWarm_Gait(benchmark::State& state) {
  runOurs(state, gaitSet(static_cast<int>(state.range(0))), true);
}
BENCHMARK(BM_QpCold_Random)->ArgName("feet")->Arg(2)->Arg(4);
BENCHMARK(BM_QpCold_Gait)->ArgName("feet")->Arg(2)->Arg(4);
BENCHMARK(BM_QpWarm_Gait)->ArgName("feet")->Arg(2)->Arg(4);

#ifdef SAG_BENCH_WITH_ALGLIB
// The problem in ALGLIB's own arrays, converted outside the timed region.
struct AlglibProblem {
  alglib::real_2d_array a, c;
  alglib::real_1d_array b, al, au, s;
};

AlglibProblem toAlglib(const Problem& p) {
  const int n = static_cast<int>(p.H.rows()), m = static_cast<int>(p.C.rows());
  AlglibProblem q;
  q.a.setlength(n, n);
  q.c.setlength(m, n);
  q.b.setlength(n);
  q.s.setlength(n);
  q.al.setlength(m);
  q.au.setlength(m);
  for (int i = 0; i < n; ++i) {
    q.b[i] = p.g[i];
    q.s[i] = 1.0 / std::sqrt(p.H(i, i));
    for (int j = 0; j < n; ++j) q.a(i, j) = p.H(i, j);
  }
  for (int i = 0; i < m; ++i) {
    q.al[i] = p.lb[i];
    q.au[i] = p.ub[i];
    for (int j = 0; j < n; ++j) q.c(i, j) = p.C(i, j);
  }
  return q;
}

void runAlglib(benchmark::State& state, const std::vector<Problem>& problems) {
  std::vector<AlglibProblem> converted;
  for (const Problem& p : problems) converted.push_back(toAlglib(p));
  const int n = static_cast<int>(problems.front().H.rows());
  // One state for the whole run (ALGLIB's cheapest use): each solve only replaces the data.
  alglib::minqpstate st;
  alglib::minqpreport rep;
  alglib::real_1d_array x;
  alglib::minqpcreate(n, st);
  alglib::minqpsetalgodenseaul(st, 1e-12, 1e4, 15);  // same settings as the test reference
  std::vector<double> ns;
  ns.reserve(state.max_iterations);
  long failures = 0;
  size_t i = 0;
  for (auto _ : state) {
    const AlglibProblem& q = converted[i++ % converted.size()];
    const auto t0 = Clock::now();
    alglib::minqpsetquadraticterm(st, q.a, false);
    alglib::minqpsetlinearterm(st, q.b);
    alglib::minqpsetlc2dense(st, q.c, q.al, q.au);
    alglib::minqpsetscale(st, q.s);
    alglib::minqpoptimize(st);
    alglib::minqpresultsbuf(st, x, rep);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(x.getcontent());
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    failures += rep.terminationtype <= 0;
  }
  reportPercentiles(state, ns);
  if (failures) state.SetLabel("FAILED: " + std::to_string(failures));
}

void BM_Alglib_Random(benchmark::State& state) {
  runAlglib(state, randomSet(static_cast<int>(state.range(0))));
}
void BM_Alglib_Gait(benchmark::State& state) {
  runAlglib(state, gaitSet(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_Alglib_Random)->ArgName("feet")->Arg(2)->Arg(4);
BENCHMARK(BM_Alglib_Gait)->ArgName("feet")->Arg(2)->Arg(4);
#else
// Without ALGLIB on the link line there is nothing to compare against; say so in the output.
void BM_Alglib_NotLinked(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(state.iterations());
  state.SetLabel("ALGLIB not linked: define SAG_BENCH_WITH_ALGLIB and link libalglib");
}
BENCHMARK(BM_Alglib_NotLinked)->Iterations(1);
#endif

}  // namespace
