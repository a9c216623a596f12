// Benchmarks of the closed-form cuboid signal (Google Benchmark).
//
//   BM_MetricsOneImpact/fast           peak, fall-off and integral of one impact (fig:signature)
//   BM_MetricsOneImpact/mode_sum       the same metrics with every eps from eq. 2.4 as written,
//                                      a fixed number of modes per axis chosen so that the
//                                      earliest time the metrics need (0.04 r^2/6K) is accurate
//                                      to 1e-12; each cosine and exponential computed afresh
//   BM_MetricsBatch/fast               150,000 impacts at random surface sites, receiver X2
//   BM_MetricsBatch/mode_sum_sample    1,000 of those impacts with the mode sum (the full batch
//                                      would take minutes); compare per impact
//
// After the runs, the program prints the per-impact ratio mode_sum / fast (CPU time, one thread)
// measured in this same
// process, and the largest relative difference of the metrics between the two methods (they
// must agree: "evaluated to the same accuracy").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/paper_cases.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {
const Cuboid box{535.0, 294.0, 209.0};
const Vec3 X2 = patch_point(box, 2);

// Uniform random points on the cuboid's surface (area-weighted faces), fixed seed.
std::vector<Vec3> surface_sites(size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = box.length, W = box.width, H = box.height;
  const double areas[3] = {W * H, L * H, L * W};
  const double total = 2 * (areas[0] + areas[1] + areas[2]);
  std::vector<Vec3> out;
  out.reserve(n);
  while (out.size() < n) {
    double r = u(rng) * total;
    int face = 0;
    while (r > 2 * areas[face]) r -= 2 * areas[face++];
    const bool high = r > areas[face];
    Vec3 p{u(rng) * L, u(rng) * W, u(rng) * H};
    p[face] = high ? box.extent(face) : 0.0;
    if (distance(p, X2) > 1.0) out.push_back(p);
  }
  return out;
}

const std::vector<Vec3>& batch() {
  static const std::vector<Vec3> b = surface_sites(150000, 42);
  return b;
}

SignalMetrics metrics_for(const Vec3& src, KernelMethod method) {
  return compute_metrics(CuboidSignal(box, DiffusionParameters{}, src, X2, method));
}

void BM_MetricsOneImpact(benchmark::State& state, KernelMethod method) {
  const Vec3 src{X2[0] + 50.0, X2[1], X2[2]};
  int evals = 0;
  for (auto _ : state) {
    const SignalMetrics m = metrics_for(src, method);
    benchmark::DoNotOptimize(m);
    evals = m.evaluations;
  }
  state.counters["eps_evaluations"] = evals;
}

void BM_MetricsBatch(benchmark::State& state, KernelMethod method, size_t count) {
  const auto& sites = batch();
  long evals = 0;
  for (auto _ : state) {
    double sum = 0.0;
    evals = 0;
    for (size_t i = 0; i < count; ++i) {
      const SignalMetrics m = metrics_for(sites[i], method);
      sum += m.integral;
      evals += m.evaluations;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["eps_evals_per_impact"] = static_cast<double>(evals) / static_cast<double>(count);
  state.counters["impacts"] = static_cast<double>(count);
  state.counters["per_impact"] = benchmark::Counter(static_cast<double>(count),
                                                    benchmark::Counter::kIsIterationInvariantRate |
                                                        benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_MetricsOneImpact, fast, KernelMethod::Automatic)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MetricsOneImpact, mode_sum, KernelMethod::FixedModes)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MetricsBatch, fast, KernelMethod::Automatic, 150000)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_MetricsBatch, mode_sum_sample, KernelMethod::FixedModes, 1000)->Unit(benchmark::kMillisecond)->Iterations(1);

// Collects the per-iteration times so the ratio can be printed at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> seconds_per_iteration;
  std::map<std::string, int> repetitions;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      // the plain runs, or the "mean" row when only aggregates are reported
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "mean") continue;
      // CPU time per iteration in seconds (one thread: the "one core" time)
      std::string name = r.run_name.str();
      const double t = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      const int n = ++repetitions[name];
      seconds_per_iteration[name] += (t - seconds_per_iteration[name]) / n;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};
}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  auto get = [&](const std::string& n) {
    for (const auto& [k, v] : rep.seconds_per_iteration)
      if (k.find(n) != std::string::npos) return v;
    return std::nan("");
  };
  const double one_fast = get("BM_MetricsOneImpact/fast"), one_modes = get("BM_MetricsOneImpact/mode_sum");
  const double batch_fast = get("BM_MetricsBatch/fast"), sample_modes = get("BM_MetricsBatch/mode_sum_sample");
  // Accuracy: the two methods on the first 1000 impacts of the batch.
  double worst = 0.0;
  for (size_t i = 0; i < 1000; ++i) {
    const SignalMetrics a = metrics_for(batch()[i], KernelMethod::Automatic);
    const SignalMetrics b = metrics_for(batch()[i], KernelMethod::FixedModes);
    for (auto [x, y] : {std::pair{a.peak_value, b.peak_value}, {a.peak_time, b.peak_time},
                        {a.fall_off_time, b.fall_off_time}, {a.integral, b.integral}})
      worst = std::max(worst, std::fabs(x - y) / std::fabs(y));
  }
  std::printf("\none impact:        fast %.3g us, mode sum %.3g us, ratio %.1f\n", one_fast * 1e6, one_modes * 1e6,
              one_modes / one_fast);
  if (std::isfinite(batch_fast) && std::isfinite(sample_modes))
    std::printf("150,000 impacts:   fast %.3f s (%.3g us per impact); mode sum %.3g us per impact (1,000 sampled);"
                " ratio %.1f\n",
                batch_fast, batch_fast / 150000 * 1e6, sample_modes / 1000 * 1e6,
                (sample_modes / 1000) / (batch_fast / 150000));
  std::printf("largest relative difference of peak, peak time, fall-off, integral between the two: %.2g\n", worst);
  return 0;
}
