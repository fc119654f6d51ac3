// DBC decoding and encoding of the ATV's frames: the table-driven codec that reads
// config/atv.dbc, against a hand-written decoder of the same message (what generating code
// from the DBC at build time would give), in the same run. Also the log and serial parsers.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>

#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "sleipnir/drivers/slcan.hpp"
#include "sleipnir/core/paths.hpp"

namespace {
using namespace sleipnir::drivers;

const AtvProtocol& protocol() {
  static const AtvProtocol p = AtvProtocol::load(sleipnir::core::source_dir().string() + "/config/atv.dbc");
  return p;
}

CanFrame feedback_frame() {
  ActuatorFeedback fb;
  fb.steering_angle_rad = 0.1234;
  fb.throttle = 0.4;
  fb.brake = 0.1;
  fb.faults.counter = true;
  fb.mode = EcuMode::kActive;
  CanFrame f;
  protocol().encode(fb, 5, f);
  return f;
}

// The peer: ActuatorFeedback decoded with shifts and masks written by hand from the DBC.
struct HandFeedback {
  double steering_rad, throttle, brake;
  unsigned faults, override_, mode, counter;
};
HandFeedback hand_decode(const CanFrame& f) {
  std::uint64_t v = 0;
  std::memcpy(&v, f.data.data(), 8);  // little-endian host
  HandFeedback h;
  h.steering_rad = double(std::int16_t(v & 0xFFFF)) * 0.0001;
  h.throttle = double((v >> 16) & 0x3FF) * 0.001;
  h.brake = double((v >> 26) & 0x3FF) * 0.001;
  h.faults = unsigned((v >> 36) & 0x3F);
  h.override_ = unsigned((v >> 44) & 1);
  h.mode = unsigned((v >> 45) & 7);
  h.counter = unsigned((v >> 48) & 0xF);
  return h;
}

void BM_DbcDecodeFeedback(benchmark::State& state) {
  const CanFrame f = feedback_frame();
  std::vector<double> values;
  for (auto _ : state) {
    auto st = protocol().dbc().decode(f, values);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(values.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DbcDecodeFeedback);

void BM_AtvDecodeFeedback(benchmark::State& state) {  // typed, with checksum and range checks
  const CanFrame f = feedback_frame();
  for (auto _ : state) {
    auto d = protocol().decode(f);
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AtvDecodeFeedback);

void BM_HandDecodeFeedback(benchmark::State& state) {  // the peer
  CanFrame f = feedback_frame();
  for (auto _ : state) {
    benchmark::DoNotOptimize(f);
    auto h = hand_decode(f);
    benchmark::DoNotOptimize(h);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HandDecodeFeedback);

void BM_AtvEncodeSteering(benchmark::State& state) {
  AtvCommandEncoder enc(protocol());
  CanFrame f;
  double a = 0.0;
  for (auto _ : state) {
    a = a > 0.5 ? -0.5 : a + 0.001;
    auto st = enc.encode(SteeringCommand{a}, f);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AtvEncodeSteering);

void BM_CandumpParseLine(benchmark::State& state) {
  CandumpRecord r;
  std::string err;
  for (auto _ : state) {
    bool ok = parse_candump_line("(1436509052.249713) can0 200#E803F401C8000000", r, err);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CandumpParseLine);

void BM_SlcanParseLine(benchmark::State& state) {
  SlcanLine l;
  std::string err;
  for (auto _ : state) {
    bool ok = parse_slcan_line("t2008E803F401C8000000", l, err);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(l);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SlcanParseLine);

}  // namespace
