#pragma once
// An in-memory CAN bus for the simulator's lock-step mode: every node attached to one
// MemoryCanNetwork receives, in order, every frame the other nodes send (as on a real bus a
// node does not receive its own frames). Timestamps come from the network's clock, so a
// simulated clock gives deterministic logs. receive() never blocks: in lock-step nothing can
// arrive while a node waits.

#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sleipnir/drivers/can_bus.hpp"

namespace sleipnir::drivers {

class MemoryCanNode;

/// A fault of the bus itself, injected by the simulator: frames lost, or held back.
struct CanImpairment {
  bool drop = false;     // frames sent are lost
  double delay_s = 0.0;  // frames sent reach the other nodes this much later (order kept)
  bool operator==(const CanImpairment&) const = default;
};

class MemoryCanNetwork {
 public:
  /// `queue_limit` frames wait per node at most; older frames beyond it are dropped and counted.
  explicit MemoryCanNetwork(const core::Clock& clock, std::size_t queue_limit = 4096);
  /// A new node on this network; the network must outlive it.
  std::unique_ptr<MemoryCanNode> attach(std::string name);
  /// Sets every node's bus-off state (a fault injection for tests and the simulator).
  void set_bus_off(bool bus_off);
  /// Impairs the frames sent from now on (fault injection); CanImpairment{} restores the bus.
  void impair(const CanImpairment& impairment);
  /// Frames lost to an impairment so far.
  std::uint64_t impaired_drops() const;

 private:
  friend class MemoryCanNode;
  void deliver(const MemoryCanNode* from, CanFrame frame);
  void deliver_locked(const MemoryCanNode* from, CanFrame frame);
  void release_due();
  void detach(MemoryCanNode* node);

  const core::Clock& clock_;
  std::size_t queue_limit_;
  mutable std::mutex mutex_;
  std::vector<MemoryCanNode*> nodes_;
  bool bus_off_ = false;
  struct InFlight {
    const MemoryCanNode* from;  // compared only, never dereferenced
    CanFrame frame;
    double due_s;
  };
  CanImpairment impairment_;
  std::deque<InFlight> in_flight_;
  std::uint64_t impaired_drops_ = 0;
};

class MemoryCanNode final : public CanBus {
 public:
  ~MemoryCanNode() override;
  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& out, double timeout_s) override;
  void set_filters(const std::vector<CanFilter>& filters) override;
  CanBusHealth health() const override;
  std::string name() const override { return "memory:" + name_; }
  /// Frames waiting to be received.
  std::size_t pending() const;

 private:
  friend class MemoryCanNetwork;
  MemoryCanNode(MemoryCanNetwork& net, std::string name) : net_(net), name_(std::move(name)) {}

  MemoryCanNetwork& net_;
  std::string name_;
  mutable std::mutex mutex_;
  std::deque<CanFrame> queue_;
  std::vector<CanFilter> filters_;
  CanBusHealth health_;
};

}  // namespace sleipnir::drivers
