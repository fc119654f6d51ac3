// One simulated second of the lock-step CAN loop at 1 kHz: the computer's commands and heartbeat
// (50 Hz), the e-stop (10 Hz) and the emulated ECU with its 50 Hz feedback, all through the
// in-memory bus and the DBC codec. The figure is simulated seconds per wall second.
#include <benchmark/benchmark.h>

#include <cmath>

#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "sleipnir/core/paths.hpp"

namespace {
using namespace sleipnir;
using namespace sleipnir::drivers;

void BM_EcuLockStepSecond(benchmark::State& state) {
  static const AtvProtocol protocol = AtvProtocol::load(sleipnir::core::source_dir().string() + "/config/atv.dbc");
  core::SimClock clock;
  MemoryCanNetwork net(clock);
  auto ecu_node = net.attach("ecu"), computer = net.attach("computer"), estop = net.attach("estop");
  sim::ActuatorEcu ecu(protocol, *ecu_node);
  AtvCommandEncoder enc(protocol), estop_enc(protocol);
  long ms = 0;
  CanFrame f;
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i, ++ms) {
      const double t = double(ms) * 1e-3;
      clock.set(t);
      if (ms % 20 == 0) {
        enc.encode(Heartbeat{true, false}, f), computer->send(f);
        enc.encode(SteeringCommand{0.5 * std::sin(t)}, f), computer->send(f);
        enc.encode(ThrottleCommand{0.3}, f), computer->send(f);
        enc.encode(BrakeCommand{0.0}, f), computer->send(f);
      }
      if (ms % 100 == 0) estop_enc.encode(EstopStatus{EstopState::kRun}, f), estop->send(f);
      ecu.step(t);
      while (computer->receive(f, 0.0) == CanStatus::kOk) benchmark::DoNotOptimize(f);
    }
  }
  benchmark::DoNotOptimize(ecu.measured());
  state.counters["sim_s_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EcuLockStepSecond)->Unit(benchmark::kMicrosecond);

}  // namespace
