// One row of the paper's Table 2 in simulation (image 8: cans at 6.1 m and 19.2 m) on the full
// 1280 x 1024 mirror box, end to end as `sleipnir sim table2` does it: place the cans, render,
// match, read the boxes. The matchers in the same run: ours dense (ZNCC), the sparse non-pixel
// method (paper preset) and OpenCV's StereoBM, the peer; the ratio to StereoBM is what compares
// across machines. One thread each.

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "sleipnir/eval/table2.hpp"

namespace {

using namespace sleipnir;

void table2_row(benchmark::State& state, const std::string& perception) {
  cv::setNumThreads(1);
  eval::Table2Setup setup;
  setup.perception = perception;
  const auto rows = eval::table2_select({8});
  double error_pct = 0.0;
  for (auto _ : state) {
    const auto r = eval::run_table2(rows, setup);
    const auto e = r.cans[1].error_pct();
    error_pct = e ? *e : 1e9;
    benchmark::DoNotOptimize(error_pct);
  }
  state.counters["far_can_error_pct"] = error_pct;  // the 19.2 m can
}

void BM_Table2RowDense(benchmark::State& state) { table2_row(state, "dense"); }
void BM_Table2RowSparsePaper(benchmark::State& state) { table2_row(state, "sparse"); }
void BM_Table2RowOpenCvStereoBm(benchmark::State& state) { table2_row(state, "bm"); }

}  // namespace

BENCHMARK(BM_Table2RowDense)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Table2RowSparsePaper)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Table2RowOpenCvStereoBm)->Unit(benchmark::kMillisecond);
