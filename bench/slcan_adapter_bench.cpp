// The emulated slcan adapter (sim/slcan_adapter.hpp) against its peer, the driver's slcan codec
// alone: one control cycle each way (4 host frames onto the bus, 4 bus frames to the host) per
// iteration, on a memory stream. The ratio adapter/codec is the adapter's own overhead (its
// command handling, the bus node, the answer writes).
#include <benchmark/benchmark.h>

#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/drivers/slcan.hpp"
#include "sleipnir/sim/slcan_adapter.hpp"

namespace {
using namespace sleipnir;
using namespace sleipnir::drivers;

const std::string kCycle = "t1008DEADBEEF01020304\rt1012A5FF\rt1024000000FF\rt10380102030405060708\r";

CanFrame feedback(std::uint32_t id) {
  return make_can_frame(id, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88});
}

void BM_SlcanAdapterCycle(benchmark::State& state) {
  core::SimClock clock;
  MemoryCanNetwork net(clock);
  auto node = net.attach("adapter"), ecu = net.attach("ecu");
  MemoryStream usb("usb");
  sim::SlcanAdapterEmulator adapter(usb, *node);
  usb.push(std::string("S6\rO\r"));
  adapter.step();
  usb.take_written();
  CanFrame f;
  for (auto _ : state) {
    usb.push(kCycle);
    for (std::uint32_t id = 0x200; id < 0x204; ++id) ecu->send(feedback(id));
    adapter.step();
    benchmark::DoNotOptimize(usb.take_written());
    while (ecu->receive(f, 0.0) == CanStatus::kOk) benchmark::DoNotOptimize(f);
  }
  state.counters["frames_per_s"] = benchmark::Counter(8.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SlcanAdapterCycle);

// The peer: the same lines split and parsed, the same frames encoded, nothing else.
void BM_SlcanCodecCycle(benchmark::State& state) {
  SlcanLineSplitter splitter;
  std::vector<std::string> lines;
  std::string out;
  for (auto _ : state) {
    lines.clear();
    splitter.feed(kCycle, lines);
    for (const auto& l : lines) {
      SlcanLine parsed;
      std::string error;
      benchmark::DoNotOptimize(parse_slcan_line(l, parsed, error));
    }
    out.clear();
    for (std::uint32_t id = 0x200; id < 0x204; ++id) out += encode_slcan_frame(feedback(id));
    benchmark::DoNotOptimize(out);
  }
  state.counters["frames_per_s"] = benchmark::Counter(8.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SlcanCodecCycle);

}  // namespace
