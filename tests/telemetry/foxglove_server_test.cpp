// The live view's server against a real Foxglove client (@foxglove/ws-protocol over ws, from
// tools/foxglove-check): what it advertises, that a viewer gets what it subscribed to and nothing
// else, a latched topic on subscribing, garbage and floods answered with a status and a close
// while the others go on, and a viewer that stops reading costing the writer nothing.

#include "sleipnir/telemetry/foxglove_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <future>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "foxglove_check.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::telemetry {
namespace {

using namespace std::chrono_literals;

/// Writes on every channel at `rate_hz` until stopped, as the stack would, counting its rounds.
class Writer {
 public:
  Writer(FoxgloveServer& s, std::vector<std::uint32_t> channels, double rate_hz, std::size_t payload_bytes)
      : thread_([this, &s, channels, rate_hz, payload_bytes] {
          const std::string pad(payload_bytes, 'x');
          for (std::uint64_t n = 0; !stop_.load(); ++n) {
            for (auto c : channels) s.write(c, 1'000'000'000ull + n * 1'000'000ull, fmt::format(R"({{"n":{},"pad":"{}"}})", n, pad));
            ++rounds_;
            std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / rate_hz));
          }
        }) {}
  ~Writer() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t rounds() const { return rounds_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> rounds_{0};
  std::thread thread_;
};

std::string url(const FoxgloveServer& s) { return "ws://" + s.address(); }

TEST(FoxgloveServer, AViewerGetsWhatItSubscribedToAndNothingElse) {
  if (const auto why = testing::foxglove_check_missing(); !why.empty()) GTEST_SKIP() << why;
  FoxgloveServer server("127.0.0.1:0");
  const auto pose = server.advertise({"/localization/pose", "foxglove.PoseInFrame", R"({"type":"object"})", false});
  const auto cmd = server.advertise({"/control/command", "sleipnir.ActuatorCommand", R"({"type":"object"})", false});
  const auto corridor = server.advertise({"/route/corridor", "foxglove.GeoJSON", R"({"type":"object"})", true});
  server.write(corridor, 5, R"({"geojson":"{}"})");  // before anyone connects: kept for later viewers
  Writer w(server, {pose, cmd}, 200.0, 10);
  const auto r = testing::run_foxglove_check("view_client.js", url(server) + " --topics /control/command,/route/corridor --count 20 --timeout 30");
  w.stop();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& j = r.json;
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["server"]["name"], "sleipnir");
  ASSERT_EQ(j["channels"].size(), 3u);
  EXPECT_EQ(j["channels"][0]["topic"], "/localization/pose");
  EXPECT_EQ(j["channels"][0]["schemaName"], "foxglove.PoseInFrame");
  EXPECT_EQ(j["channels"][0]["encoding"], "json");
  EXPECT_GE(j["topics"]["/control/command"]["count"].get<int>(), 20);
  EXPECT_EQ(j["topics"]["/route/corridor"]["count"], 1) << "the latched corridor, sent on subscribing";
  EXPECT_EQ(j["topics"]["/route/corridor"]["times_ns"][0], "5");
  EXPECT_FALSE(j["topics"].contains("/localization/pose"));
  EXPECT_EQ(j["unsubscribed_messages"], 0) << "nothing it did not ask for";
  EXPECT_TRUE(j["status"].empty()) << j["status"].dump();
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  // In order, one every writer round.
  const auto& times = j["topics"]["/control/command"]["times_ns"];
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_LT(std::stoull(times[i - 1].get<std::string>()), std::stoull(times[i].get<std::string>()));
  EXPECT_TRUE(j["topics"]["/control/command"]["first"].contains("n"));
  EXPECT_EQ(server.stats().connected, 1u);
}

TEST(FoxgloveServer, GarbageAndFloodsAreAnsweredWithAStatusAndAClose) {
  if (const auto why = testing::foxglove_check_missing(); !why.empty()) GTEST_SKIP() << why;
  ViewOptions o;
  o.max_message_kib = 4;
  FoxgloveServer server("127.0.0.1:0", o);
  const auto cmd = server.advertise({"/control/command", "sleipnir.ActuatorCommand", R"({"type":"object"})", false});
  Writer w(server, {cmd}, 100.0, 10);
  // A good viewer the whole time, beside the bad ones.
  auto good = std::async(std::launch::async, [&] {
    return testing::run_foxglove_check("view_client.js", url(server) + " --topics /control/command --count 150 --timeout 40");
  });
  struct Case {
    const char* send;
    const char* status;  // in the status message
    int close_code;
  };
  const std::string big = "'" + std::string(8 * 1024, 'x') + "'";
  const std::vector<Case> cases = {
      {"'this is not json'", "a message that is not a JSON object", 1008},
      {"'{\"op\":\"reboot\"}'", "an unknown operation \"reboot\"", 1008},
      {"'{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":-1,\"channelId\":1}]}'", "a subscription that is not", 1008},
  };
  for (const auto& c : cases) {
    const auto r = testing::run_foxglove_check("view_client.js", url(server) + " --send " + c.send + " --timeout 20");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_TRUE(r.json.is_object()) << r.output;
    ASSERT_FALSE(r.json["status"].empty()) << c.send << ": " << r.output;
    EXPECT_EQ(r.json["status"][0]["level"], 2);
    EXPECT_NE(r.json["status"][0]["message"].get<std::string>().find(c.status), std::string::npos) << r.json["status"].dump();
    ASSERT_TRUE(r.json["close"].is_object()) << r.output;
    EXPECT_EQ(r.json["close"]["code"], c.close_code) << r.output;
  }
  // Too large a message: closed as too big.
  const auto r = testing::run_foxglove_check("view_client.js", url(server) + " --send " + big + " --timeout 20");
  ASSERT_TRUE(r.json.is_object()) << r.output;
  ASSERT_TRUE(r.json["close"].is_object()) << r.output;
  EXPECT_EQ(r.json["close"]["code"], 1009) << r.output;

  const auto g = good.get();
  w.stop();
  ASSERT_TRUE(g.json.is_object()) << g.output;
  EXPECT_GE(g.json["topics"]["/control/command"]["count"].get<int>(), 150) << "the good viewer went on: " << g.output;
  EXPECT_TRUE(g.json["status"].empty());
  EXPECT_TRUE(g.json["errors"].empty()) << g.json["errors"].dump();
  EXPECT_GE(server.stats().disconnected_for_input, 3u);
}

// A viewer that subscribes and then reads nothing: a raw WebSocket client with a tiny receive buffer.
int stalled_viewer(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  const std::string req = fmt::format(
      "GET / HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n",
      port);
  if (::send(fd, req.data(), req.size(), 0) != ssize_t(req.size())) return -1;
  std::string head;
  char c;
  while (head.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) head += c;
  if (head.find(" 101 ") == std::string::npos) return -1;
  const std::string sub = R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})";
  std::string frame = {char(0x81), char(0x80 | sub.size())};
  const char mask[4] = {1, 2, 3, 4};
  frame.append(mask, 4);
  for (std::size_t i = 0; i < sub.size(); ++i) frame += char(sub[i] ^ mask[i % 4]);
  ::send(fd, frame.data(), frame.size(), 0);
  return fd;  // and never read again
}

TEST(FoxgloveServer, AViewerThatStopsReadingCostsTheWriterNothing) {
  ViewOptions o;
  o.max_queued_kib = 512;
  o.send_buffer_kib = 64;
  FoxgloveServer server("127.0.0.1:0", o);
  const auto images = server.advertise({"/camera/image", "foxglove.CompressedImage", R"({"type":"object"})", false});
  const int fd = stalled_viewer(server.port());
  ASSERT_GE(fd, 0);
  for (int i = 0; i < 200 && !server.wants(images); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(server.wants(images)) << "the viewer subscribed";
  Writer w(server, {images}, 50.0, 100 * 1024);  // 5 MB/s of pictures
  for (int i = 0; i < 1000 && server.stats().dropped < 20; ++i) std::this_thread::sleep_for(10ms);
  // The viewer's queue is full and it reads nothing: a write() that waited for it would never
  // return. The writer goes on round after round, each message dropped for that viewer.
  const auto rounds_when_full = w.rounds();
  for (int i = 0; i < 1000 && w.rounds() < rounds_when_full + 20; ++i) std::this_thread::sleep_for(10ms);
  const auto rounds_after = w.rounds();
  w.stop();
  ::close(fd);
  const auto s = server.stats();
  EXPECT_GE(s.dropped, 20u) << "messages the viewer could not take were dropped";
  EXPECT_GT(s.sent, 0u);
  EXPECT_GE(rounds_after, rounds_when_full + 20) << "write() went on while the viewer's queue was full";
  EXPECT_EQ(s.sent + s.dropped, w.rounds()) << "every message queued or dropped";
  // What went its way is bounded by its queue and the sockets' buffers (the kernel doubles
  // SO_SNDBUF), not by what was written: twice that, for the frames in flight.
  EXPECT_LE(s.sent * 100 * 1024, 2 * std::uint64_t(o.max_queued_kib + 4 * o.send_buffer_kib) * 1024)
      << s.sent << " of " << w.rounds() << " messages queued";
  std::printf("  stalled viewer: %llu of %llu messages queued, %llu dropped\n", (unsigned long long)s.sent,
              (unsigned long long)w.rounds(), (unsigned long long)s.dropped);
}

TEST(FoxgloveServer, ListensOnLoopbackForAPortAndRefusesABadAddressByName) {
  FoxgloveServer a("0");
  EXPECT_EQ(a.address().rfind("127.0.0.1:", 0), 0u) << a.address();
  for (const char* bad : {"127.0.0.1:99999", "127.0.0.1:", "localhost:port", "203.0.113.1:8765"}) {
    try {
      FoxgloveServer s(bad);
      ADD_FAILURE() << "listened on " << bad;
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(bad, 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace sleipnir::telemetry
