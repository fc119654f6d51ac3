// The stack's GPS receiver in lock-step with the emulator: sim clock, memory stream, start-up
// configuration of the Navcom, fixes stamped on the stack's clock.

#include "sleipnir/drivers/gps_receiver.hpp"

#include <gtest/gtest.h>

#include "sleipnir/sim/gps_emulator.hpp"

namespace sleipnir::sim {
namespace {

TEST(GpsReceiver, LockStepWithTheEmulatorConfiguresTheNavcomAndStampsFixes) {
  core::SimClock clock;
  drivers::MemoryStream stream;
  drivers::GpsDecoderOptions options;  // auto
  options.navcom.output_interval_s = 0.2;
  drivers::GpsReceiver receiver(stream, clock, options);
  GpsEmulator emu({35.0, -117.5, 650.0});  // starts at 10 Hz
  std::vector<drivers::ReceivedFix> fixes;
  for (int k = 0; k <= 300; ++k) {  // 3 s at 100 Hz
    clock.set(k * 0.01);
    emu.receive_from_host(stream.take_written());  // the host's commands reach the receiver
    stream.push(emu.step(clock.now_s(), {1.0 * clock.now_s(), 0.0, 0.0, 1.0, 0.0, 0.0}));
    receiver.poll(0.0, fixes);
  }
  EXPECT_TRUE(receiver.configured());
  EXPECT_EQ(receiver.protocol(), drivers::GpsProtocol::kNavcom);
  EXPECT_EQ(emu.counters().acks, 3u);
  EXPECT_EQ(receiver.decoder().summary().units, 3u + fixes.size());  // 3 ACKs + PVT frames
  // The first epoch (t = 0) made it recognise the Navcom; from then on 5 Hz as requested.
  ASSERT_GE(fixes.size(), 14u);
  EXPECT_DOUBLE_EQ(fixes[0].received_s, 0.0);
  for (std::size_t i = 1; i < fixes.size(); ++i) {
    EXPECT_NEAR(fixes[i].received_s - fixes[i - 1].received_s, i == 1 ? 0.1 : 0.2, 1e-9);
    EXPECT_NEAR(*fixes[i].fix.time_utc_s - emu.options().start_utc_s, fixes[i].received_s, 1e-6);
  }
}

}  // namespace
}  // namespace sleipnir::sim
