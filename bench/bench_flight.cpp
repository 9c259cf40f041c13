// Benchmarks of the MPC tracker and its QP solver (docs/flight.md, "MPC tracker and QP solver").
#include <benchmark/benchmark.h>

#include <cmath>

#include "uvswarm/flight/mpc.hpp"
#include "uvswarm/flight/qp.hpp"

using uvswarm::flight::ConstraintSet;
using uvswarm::flight::MpcParams;
using uvswarm::flight::MpcTracker;
using uvswarm::geometry::Vec3;

namespace {

// A flight that keeps all four axes busy: a new target (up to 8 m away, and a heading) every 2 s.
Vec3 target_at(int k) {
  const double s = 0.37 * (k / 200);
  return {8 * std::sin(3.1 * s), 8 * std::cos(1.7 * s), 2 + 1.5 * std::sin(2.3 * s)};
}

void mpc_step(benchmark::State& state, int replan_period_ticks) {
  MpcParams params;
  params.replan_period_ticks = replan_period_ticks;
  MpcTracker mpc(params, ConstraintSet::medium());
  int k = 0;
  for (int i = 0; i < 300; ++i, ++k) {  // Warm-up: in flight.
    if (k % 200 == 0) mpc.set_target(target_at(k), 0.9 * (k / 200 % 7) - 3);
    mpc.step();
  }
  const long solves0 = mpc.stats().solves, iterations0 = mpc.stats().iterations;
  for (auto _ : state) {
    if (k % 200 == 0) mpc.set_target(target_at(k), 0.9 * (k / 200 % 7) - 3);
    benchmark::DoNotOptimize(mpc.step());
    ++k;
  }
  const double solves = static_cast<double>(mpc.stats().solves - solves0);
  state.counters["axis_solves_per_tick"] = solves / static_cast<double>(state.iterations());
  state.counters["iterations_per_solve"] = static_cast<double>(mpc.stats().iterations - iterations0) / std::max(1.0, solves);
  state.counters["max_iterations"] = mpc.stats().max_iterations;
  state.counters["failures"] = static_cast<double>(mpc.stats().failures);
  state.SetItemsProcessed(state.iterations());  // ticks
}

}  // namespace

// One 10 ms tick of the tracker, 4 axes; Arg: replan period in ticks (default 20).
static void BM_MpcStep(benchmark::State& state) { mpc_step(state, static_cast<int>(state.range(0))); }
BENCHMARK(BM_MpcStep)->Arg(20)->Arg(10)->Arg(1);

// The swarm's use: a target that moves on (r_k = r_{k-1} + r_d), updated at lambda = 10 Hz,
// here along a 10 m circle at 2 m/s with the heading along the motion, climbing slowly: all four
// axes busy all the time. Arg: replan period in ticks.
static void BM_MpcStepMovingTarget(benchmark::State& state) {
  MpcParams params;
  params.replan_period_ticks = static_cast<int>(state.range(0));
  MpcTracker mpc(params, ConstraintSet::medium());
  int k = 0;
  const auto update = [&] {
    const double t = 0.01 * k, w = 0.2;
    mpc.set_target(Vec3(10 * std::cos(w * t), 10 * std::sin(w * t), 2 + 0.05 * t), w * t + M_PI / 2);
  };
  for (; k < 1000; ++k) {
    if (k % 10 == 0) update();
    mpc.step();
  }
  const long solves0 = mpc.stats().solves, iterations0 = mpc.stats().iterations;
  for (auto _ : state) {
    if (k % 10 == 0) update();
    benchmark::DoNotOptimize(mpc.step());
    ++k;
  }
  const double solves = static_cast<double>(mpc.stats().solves - solves0);
  state.counters["axis_solves_per_tick"] = solves / static_cast<double>(state.iterations());
  state.counters["iterations_per_solve"] = static_cast<double>(mpc.stats().iterations - iterations0) / std::max(1.0, solves);
  state.counters["failures"] = static_cast<double>(mpc.stats().failures);
  state.SetItemsProcessed(state.iterations());  // ticks
}
BENCHMARK(BM_MpcStepMovingTarget)->Arg(20)->Arg(10)->Arg(1);

// One axis QP of the horizon (x axis, 5 m step, mid-acceleration), cold and warm-started from its
// own solution.
static void BM_QpSolveAxis(benchmark::State& state) {
  MpcParams params;
  MpcTracker mpc(params, ConstraintSet::medium());
  mpc.set_target(Vec3(5, 0, 0), 0.0);
  for (int k = 0; k < 101; ++k) mpc.step();  // Replanned at tick 100: mid-acceleration.
  // Rebuild the problem the tracker solved from its plan's initial state.
  uvswarm::flight::QpProblem p;
  p.stages.resize(40);
  const auto t = mpc.node_times_s();
  for (std::size_t i = 0; i < 40; ++i) {
    const double h = t[i] - (i == 0 ? 0.0 : t[i - 1]);
    auto& st = p.stages[i];
    st.A = uvswarm::flight::chain_transition(h);
    st.B = uvswarm::flight::chain_input(h);
    st.Q = uvswarm::flight::QpVec4(1, 0.4, 0.03, 0.03).asDiagonal();
    st.q = uvswarm::flight::QpVec4(-5, 0, 0, 0);
    st.R = 1e-6;
    st.w_lb << -40, -INFINITY, -4, -2, -40;
    st.w_ub << 40, INFINITY, 4, 2, 40;
    st.soft_weight << 0, 0, 1e4, 1e4, 1e4;
  }
  p.x0 = mpc.plan(MpcTracker::kX).x[0];
  uvswarm::flight::QpSolver solver(40, params.qp);
  uvswarm::flight::QpSolution sol;
  const bool warm = state.range(0) != 0;
  solver.solve(p, sol);
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(p, sol, warm));
  state.counters["iterations"] = sol.iterations;
}
BENCHMARK(BM_QpSolveAxis)->Arg(0)->Arg(1);
