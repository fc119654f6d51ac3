// Corridor queries on the 2004 Grand Challenge race RDDF (2586 waypoints, 229 km).
// Goals: under 1 us per inside/offset query; load and index under 20 ms.

#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/core/paths.hpp"

namespace {

using sleipnir::navigation::Corridor;

std::string race_file() {
  const auto p = sleipnir::core::source_dir().parent_path() / "shared/data/routes/dgc2004/RDDF.txt";
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// Points scattered around the whole route, most inside the corridor, some outside.
std::vector<Eigen::Vector2d> probe_points(const Corridor& c, int n, double sigma_m = 40.0) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> station(0.0, c.length_m());
  std::normal_distribution<double> off(0.0, sigma_m);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double s = station(rng), yaw = c.heading_at_station_rad(s);
    pts.push_back(c.point_at_station(s) + off(rng) * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw)));
  }
  return pts;
}

void BM_LoadAndIndex(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  for (auto _ : state) {
    Corridor c(sleipnir::navigation::load_rddf(file));
    benchmark::DoNotOptimize(c.length_m());
  }
}
BENCHMARK(BM_LoadAndIndex)->Unit(benchmark::kMillisecond);

void BM_Query(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  const Corridor c(sleipnir::navigation::load_rddf(file));
  const auto pts = probe_points(c, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.query(pts[i++ & 4095]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Query)->Unit(benchmark::kNanosecond);

// A vehicle's case: points within a couple of metres of the centerline.
void BM_QueryOnRoute(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  const Corridor c(sleipnir::navigation::load_rddf(file));
  const auto pts = probe_points(c, 4096, 2.0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.query(pts[i++ & 4095]));
  }
}
BENCHMARK(BM_QueryOnRoute)->Unit(benchmark::kNanosecond);

void BM_Contains(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  const Corridor c(sleipnir::navigation::load_rddf(file));
  const auto pts = probe_points(c, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.contains(pts[i++ & 4095]));
  }
}
BENCHMARK(BM_Contains)->Unit(benchmark::kNanosecond);

void BM_QueryNearStation(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  const Corridor c(sleipnir::navigation::load_rddf(file));
  const auto pts = probe_points(c, 4096);
  std::vector<double> st;
  for (const auto& p : pts) st.push_back(c.query(p).station_m);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 4095;
    benchmark::DoNotOptimize(c.query_near_station(pts[k], st[k] - 10.0, st[k] + 30.0));
  }
}
BENCHMARK(BM_QueryNearStation)->Unit(benchmark::kNanosecond);

void BM_PointAtStation(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  const Corridor c(sleipnir::navigation::load_rddf(file));
  double s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.point_at_station(s));
    s = s > c.length_m() ? 0 : s + 97.3;
  }
}
BENCHMARK(BM_PointAtStation)->Unit(benchmark::kNanosecond);

void BM_SpeedProfileWholeRace(benchmark::State& state) {
  const auto file = race_file();
  if (file.empty()) return state.SkipWithError("../shared/data/routes/dgc2004/RDDF.txt not found");
  const Corridor c(sleipnir::navigation::load_rddf(file));
  for (auto _ : state) {
    sleipnir::navigation::SpeedProfile p(c, {});
    benchmark::DoNotOptimize(p.time_s());
  }
}
BENCHMARK(BM_SpeedProfileWholeRace)->Unit(benchmark::kMillisecond);

}  // namespace
