// GPS decode throughput (MB/s): NMEA 0183 and Navcom NCT, on emulator-generated streams (always
// available, deterministic) and on the real gpsd captures when ../shared/data is present.
// Baseline in the same run: framing + checksum only (split at line ends, XOR, compare), the work
// any NMEA parser must do before decoding a field; the ratio says what decoding costs on top.
//
//   build/bench/gps_decode_bench --benchmark_min_time=0.5

#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/core/paths.hpp"

namespace {

using namespace sleipnir;

std::vector<std::uint8_t> emulated(const std::string& protocol, std::size_t min_bytes) {
  sim::GpsEmulatorOptions o;
  o.protocol = protocol;
  o.rate_hz = 20.0;
  o.position_noise_m = 0.5;
  o.velocity_noise_mps = 0.1;
  sim::GpsEmulator emu({35.0, -117.5, 650.0}, o);
  std::vector<std::uint8_t> out;
  for (int k = 0; out.size() < min_bytes; ++k) {
    const double t = k * 0.05;
    const auto b = emu.step(t, {5.0 * t, 2.0 * t, 0.0, 5.0, 2.0, 0.0});
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

std::filesystem::path shared_gps_dir() {
  if (const char* env = std::getenv("SLEIPNIR_SHARED_DATA"); env && *env) return std::filesystem::path(env) / "gps/gpsd";
  return sleipnir::core::source_dir().parent_path() / "shared/data/gps/gpsd";
}

std::vector<std::uint8_t> real_nmea() {
  std::vector<std::uint8_t> all;
  const char* names[] = {"bt451", "nl2008u", "rst39", "humminbird-M37", "garmin15x", "haicom-305N", "bu353-glonass",
                         "hemi", "garmin-10x", "tr737A+", "motorola-t805", "gp-320fw-2019-04-07-coldboot"};
  for (const char* n : names) {
    const auto p = shared_gps_dir() / (std::string(n) + ".log");
    if (!std::filesystem::exists(p)) return {};
    const auto c = drivers::read_gpsd_capture(p.string());
    all.insert(all.end(), c.bytes.begin(), c.bytes.end());
  }
  return all;
}

std::vector<std::uint8_t> real_navcom() {
  const auto p = shared_gps_dir() / "history-7c78d5fdc/navcom.log";
  if (!std::filesystem::exists(p)) return {};
  return drivers::read_gpsd_capture(p.string()).bytes;
}

void decode(benchmark::State& state, const std::vector<std::uint8_t>& bytes, const char* protocol) {
  if (bytes.empty()) {
    state.SkipWithError("shared data not found (../shared/data/gps/gpsd)");
    return;
  }
  std::vector<drivers::GpsFix> fixes;
  fixes.reserve(4096);
  std::uint64_t epochs = 0;
  for (auto _ : state) {
    drivers::GpsDecoderOptions o;
    o.protocol = protocol;
    drivers::GpsDecoder d(o);
    fixes.clear();
    d.push(bytes, fixes);
    d.flush(fixes);
    epochs += fixes.size();
    benchmark::DoNotOptimize(fixes.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["epochs/s"] = benchmark::Counter(static_cast<double>(epochs), benchmark::Counter::kIsRate);
}

void BM_NmeaDecodeEmulated(benchmark::State& state) {
  static const auto bytes = emulated("nmea", 1 << 20);
  decode(state, bytes, "nmea");
}
void BM_NmeaDecodeEmulatedAutoDetect(benchmark::State& state) {
  static const auto bytes = emulated("nmea", 1 << 20);
  decode(state, bytes, "auto");
}
void BM_NmeaDecodeGpsdCaptures(benchmark::State& state) {
  static const auto bytes = real_nmea();
  decode(state, bytes, "nmea");
}
void BM_NavcomDecodeEmulated(benchmark::State& state) {
  static const auto bytes = emulated("navcom", 1 << 20);
  decode(state, bytes, "navcom");
}
void BM_NavcomDecodeGpsdCapture(benchmark::State& state) {
  static const auto bytes = real_navcom();
  decode(state, bytes, "navcom");
}

/// Baseline: find each line, XOR the bytes between '$' and '*', compare with the hex digits.
void BM_NmeaChecksumOnlyBaseline(benchmark::State& state) {
  static const auto bytes = emulated("nmea", 1 << 20);
  for (auto _ : state) {
    std::size_t good = 0;
    const auto* p = bytes.data();
    const auto* end = p + bytes.size();
    while (p < end) {
      const auto* nl = static_cast<const std::uint8_t*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!nl) nl = end;
      const auto* star = static_cast<const std::uint8_t*>(std::memchr(p, '*', static_cast<std::size_t>(nl - p)));
      if (*p == '$' && star && nl - star >= 3) {
        std::uint8_t x = 0;
        for (const auto* q = p + 1; q < star; ++q) x ^= *q;
        auto hex = [](std::uint8_t c) { return c <= '9' ? c - '0' : c - 'A' + 10; };
        good += x == static_cast<std::uint8_t>(hex(star[1]) * 16 + hex(star[2]));
      }
      p = nl + 1;
    }
    benchmark::DoNotOptimize(good);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

BENCHMARK(BM_NmeaChecksumOnlyBaseline);
BENCHMARK(BM_NmeaDecodeEmulated);
BENCHMARK(BM_NmeaDecodeEmulatedAutoDetect);
BENCHMARK(BM_NmeaDecodeGpsdCaptures);
BENCHMARK(BM_NavcomDecodeEmulated);
BENCHMARK(BM_NavcomDecodeGpsdCapture);

}  // namespace
