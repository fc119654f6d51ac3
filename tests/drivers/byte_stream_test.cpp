// Byte streams: memory (lock-step), replay, and a real pseudo-terminal read through libserial.

#include "sleipnir/drivers/byte_stream.hpp"

#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "gpsd_oracle.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/pseudo_terminal.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

TEST(MemoryStream, DeliversPushedBytesInOrderAndKeepsHostWrites) {
  MemoryStream s;
  std::vector<std::uint8_t> buf(4);
  EXPECT_EQ(s.read(buf, 0.0).status, StreamStatus::kTimeout);
  s.push(std::string("abcdef"));
  auto r = s.read(buf, 0.0);
  EXPECT_EQ(r.bytes, 4u);
  EXPECT_EQ(std::string(buf.begin(), buf.end()), "abcd");
  r = s.read(buf, 0.0);
  EXPECT_EQ(r.bytes, 2u);
  s.close();
  EXPECT_EQ(s.read(buf, 0.0).status, StreamStatus::kEnd);
  const std::vector<std::uint8_t> cmd = {1, 2, 3};
  s.write(cmd);
  EXPECT_EQ(s.take_written(), cmd);
  EXPECT_TRUE(s.take_written().empty());
}

TEST(ReplayStream, ChunksThenEnds) {
  ReplayStream s(std::vector<std::uint8_t>(10, 7), "ten", 4);
  std::vector<std::uint8_t> buf(100);
  EXPECT_EQ(s.read(buf, 0).bytes, 4u);
  EXPECT_EQ(s.read(buf, 0).bytes, 4u);
  EXPECT_EQ(s.read(buf, 0).bytes, 2u);
  EXPECT_EQ(s.read(buf, 0).status, StreamStatus::kEnd);
}

TEST(ReplayStream, MissingFileNamesIt) {
  try {
    ReplayStream::from_file("/nonexistent/gps.log");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/gps.log");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/gps.log: no such file"), std::string::npos);
  }
}

TEST(SerialPort, RefusesUnsupportedBaudAndMissingDevice) {
  EXPECT_THROW(SerialPortStream({"/dev/null", 1234}), core::InputError);
  try {
    SerialPortStream s({"/dev/does-not-exist", 9600});
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.source(), "/dev/does-not-exist");
  }
  EXPECT_TRUE(is_supported_baud(4800));
  EXPECT_TRUE(is_supported_baud(115200));
  EXPECT_FALSE(is_supported_baud(230400));
}

TEST(GpsdCapture, MidFileCommentsRemovedFromTextButNotFromBinary) {
  const std::string text = "# Name: x\n# Date: 2009-12-09\n$A*00\r\n# segment\n$B*00\r\n";
  const auto c = parse_gpsd_capture(std::vector<std::uint8_t>(text.begin(), text.end()), "t.log");
  EXPECT_EQ(std::string(c.bytes.begin(), c.bytes.end()), "$A*00\r\n$B*00\r\n");
  EXPECT_EQ(c.date, "2009-12-09");
  EXPECT_EQ(c.comments.size(), 3u);
  std::vector<std::uint8_t> bin = {'#', ' ', 'h', '\n', 0x02, 0x99, 0x66, 0xB1, '\n', '#', 0xF0, 0x81, 0x00};
  const auto b = parse_gpsd_capture(bin, "b.log");
  EXPECT_EQ(b.bytes, std::vector<std::uint8_t>(bin.begin() + 4, bin.end()));
}

/// Plays `bytes` into the pty master at `baud` (10 bits a byte on an 8N1 line) from a thread, reads the
/// slave through libserial, and returns what the driver decoded.
std::vector<GpsFix> decode_through_pty(const std::vector<std::uint8_t>& bytes, int baud, GpsProtocol* protocol) {
  PseudoTerminal pty;
  SerialPortStream port({pty.slave_path(), baud});
  std::thread writer([&] {
    const double bytes_per_s = baud / 10.0;
    const auto start = std::chrono::steady_clock::now();
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const auto due = std::min(bytes.size(), static_cast<std::size_t>(elapsed_s * bytes_per_s) + 1);
      if (due > sent) {
        pty.write(std::span(bytes.data() + sent, due - sent));
        sent = due;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  GpsDecoder decoder;
  std::vector<GpsFix> fixes;
  std::vector<std::uint8_t> buf(512);
  std::size_t received = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (received < bytes.size() && std::chrono::steady_clock::now() < deadline) {
    const auto r = port.read(buf, 0.2);
    if (r.status == StreamStatus::kError) break;
    received += r.bytes;
    decoder.push(std::span(buf.data(), r.bytes), fixes);
  }
  writer.join();
  decoder.flush(fixes);
  EXPECT_EQ(received, bytes.size());
  *protocol = decoder.protocol();
  return fixes;
}

void expect_same_fixes(const std::vector<GpsFix>& a, const std::vector<GpsFix>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].mode, b[i].mode);
    EXPECT_EQ(a[i].time_utc_s, b[i].time_utc_s);
    EXPECT_EQ(a[i].latitude_deg, b[i].latitude_deg);
    EXPECT_EQ(a[i].longitude_deg, b[i].longitude_deg);
    EXPECT_EQ(a[i].altitude_msl_m, b[i].altitude_msl_m);
    EXPECT_EQ(a[i].speed_mps, b[i].speed_mps);
  }
}

// gpsd's regression suite plays its captures at 38400 baud (README); so do we.
constexpr int kCaptureBaud = 38400;

TEST(PseudoTerminal, NavcomCaptureThroughLibserialDecodesAsFromTheFile) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/navcom.log");
  const auto capture = read_gpsd_capture(log.string());
  const auto from_file = testing::decode_capture(log.string());
  GpsProtocol protocol{};
  const auto through_pty = decode_through_pty(capture.bytes, kCaptureBaud, &protocol);
  EXPECT_EQ(protocol, GpsProtocol::kNavcom);
  EXPECT_EQ(through_pty.size(), 6u);
  expect_same_fixes(through_pty, from_file.fixes);
}

TEST(PseudoTerminal, NmeaCaptureThroughLibserialDecodesAsFromTheFile) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/tr737A+.log");
  const auto capture = read_gpsd_capture(log.string());
  GpsDecoder plain;  // no assumed date, as the live path has none
  std::vector<GpsFix> from_file;
  plain.push(capture.bytes, from_file);
  plain.flush(from_file);
  GpsProtocol protocol{};
  const auto through_pty = decode_through_pty(capture.bytes, kCaptureBaud, &protocol);
  EXPECT_EQ(protocol, GpsProtocol::kNmea);
  EXPECT_GT(through_pty.size(), 5u);
  expect_same_fixes(through_pty, from_file);
}

TEST(PseudoTerminal, TryWriteFillsWhatNobodyReadsAndNeverWaits) {
  PseudoTerminal pty;
  const std::vector<std::uint8_t> chunk(1000, 'x');
  std::size_t written = 0;
  StreamResult r;
  for (int k = 0; k < 1000; ++k) {  // at most 1 MB; a pty holds far less
    r = pty.try_write(chunk);
    written += r.bytes;
    if (r.bytes < chunk.size()) break;
  }
  EXPECT_EQ(r.status, StreamStatus::kOk) << "full is not an error";
  EXPECT_LT(r.bytes, chunk.size()) << "the pty filled up";
  EXPECT_GT(written, 4000u);
  EXPECT_EQ(pty.try_write(chunk).bytes, 0u);

  SerialPortStream port({pty.slave_path(), 115200});  // a reader comes: room again
  std::vector<std::uint8_t> buf(65536);
  for (int k = 0; k < 200 && port.read(buf, 0.01).bytes > 0; ++k) {
  }
  EXPECT_EQ(pty.try_write(chunk).bytes, chunk.size());
}

}  // namespace
}  // namespace sleipnir::drivers
