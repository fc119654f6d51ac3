// What the real-time bench (sim/bench.hpp) costs the machine it shares with the stack under test:
// one second of world time as `sleipnir sim bench` runs it (step() every millisecond, 200 Hz
// physics, 10 Hz GPS epochs, 50 Hz ECU feedback, 10 Hz e-stop), on a simulated clock so that
// the loop runs flat out. No host is attached: the adapter stays closed and the GPS bytes fill the
// pty and are then dropped, as before drive connects. The figure world_s_per_s is how many times
// faster than real time the bench runs; its inverse is the share of one core it needs.
#include <benchmark/benchmark.h>

#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/sim/bench.hpp"
#include "sleipnir/core/paths.hpp"

namespace {
using namespace sleipnir;

void BM_BenchWorldSecond(benchmark::State& state) {
  const navigation::Corridor corridor(navigation::load_rddf(sleipnir::core::source_dir().string() + "/routes/site_visit.rddf"));
  core::SimClock clock;
  sim::Bench bench(corridor, clock);
  for (auto _ : state) {
    for (int ms = 0; ms < 1000; ++ms) {
      clock.advance(0.001);
      bench.step();
    }
  }
  benchmark::DoNotOptimize(bench.state());
  state.counters["world_s_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BenchWorldSecond)->Unit(benchmark::kMillisecond);

}  // namespace
