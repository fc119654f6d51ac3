#include "sleipnir/drivers/memory_can_bus.hpp"

#include <algorithm>

namespace sleipnir::drivers {

MemoryCanNetwork::MemoryCanNetwork(const core::Clock& clock, std::size_t queue_limit)
    : clock_(clock), queue_limit_(queue_limit) {}

std::unique_ptr<MemoryCanNode> MemoryCanNetwork::attach(std::string name) {
  std::unique_ptr<MemoryCanNode> node(new MemoryCanNode(*this, std::move(name)));
  std::lock_guard lock(mutex_);
  nodes_.push_back(node.get());
  node->health_.bus_off = bus_off_;
  return node;
}

void MemoryCanNetwork::set_bus_off(bool bus_off) {
  std::lock_guard lock(mutex_);
  bus_off_ = bus_off;
  for (auto* n : nodes_) {
    std::lock_guard node_lock(n->mutex_);
    n->health_.bus_off = bus_off;
    if (bus_off) {
      // The controller reports the transition with an error frame, as SocketCAN does.
      CanFrame e;
      e.error = true;
      e.id = can_error::kBusOff;
      e.dlc = 8;
      e.timestamp_s = clock_.now_s();
      n->queue_.push_back(e);
      ++n->health_.error_frames;
    }
  }
}

void MemoryCanNetwork::impair(const CanImpairment& impairment) {
  std::lock_guard lock(mutex_);
  impairment_ = impairment;
}

std::uint64_t MemoryCanNetwork::impaired_drops() const {
  std::lock_guard lock(mutex_);
  return impaired_drops_;
}

void MemoryCanNetwork::deliver(const MemoryCanNode* from, CanFrame frame) {
  const double now = clock_.now_s();
  std::lock_guard lock(mutex_);
  if (impairment_.drop) {
    ++impaired_drops_;
    return;
  }
  if (impairment_.delay_s > 0.0 || !in_flight_.empty()) {
    // Held back; a frame never overtakes one sent before it.
    const double due = std::max(now + impairment_.delay_s, in_flight_.empty() ? now : in_flight_.back().due_s);
    in_flight_.push_back({from, frame, due});
    while (!in_flight_.empty() && in_flight_.front().due_s <= now) {
      deliver_locked(in_flight_.front().from, in_flight_.front().frame);
      in_flight_.pop_front();
    }
    return;
  }
  deliver_locked(from, frame);
}

void MemoryCanNetwork::release_due() {
  std::lock_guard lock(mutex_);
  if (in_flight_.empty()) return;
  const double now = clock_.now_s();
  while (!in_flight_.empty() && in_flight_.front().due_s <= now) {
    deliver_locked(in_flight_.front().from, in_flight_.front().frame);
    in_flight_.pop_front();
  }
}

void MemoryCanNetwork::deliver_locked(const MemoryCanNode* from, CanFrame frame) {
  frame.timestamp_s = clock_.now_s();
  for (auto* n : nodes_) {
    if (n == from) continue;
    std::lock_guard node_lock(n->mutex_);
    if (!passes_filters(n->filters_, frame)) continue;
    if (n->queue_.size() >= queue_limit_) {
      n->queue_.pop_front();
      ++n->health_.rx_dropped;
    }
    n->queue_.push_back(frame);
  }
}

void MemoryCanNetwork::detach(MemoryCanNode* node) {
  std::lock_guard lock(mutex_);
  nodes_.erase(std::remove(nodes_.begin(), nodes_.end(), node), nodes_.end());
}

MemoryCanNode::~MemoryCanNode() { net_.detach(this); }

CanStatus MemoryCanNode::send(const CanFrame& frame) {
  if (!is_valid(frame) || frame.error) return CanStatus::kInvalid;
  {
    std::lock_guard lock(mutex_);
    if (health_.bus_off) return CanStatus::kBusOff;
    ++health_.tx_frames;
  }
  net_.deliver(this, frame);
  return CanStatus::kOk;
}

CanStatus MemoryCanNode::receive(CanFrame& out, double /*timeout_s*/) {
  net_.release_due();
  std::lock_guard lock(mutex_);
  if (queue_.empty()) return CanStatus::kTimeout;
  out = queue_.front();
  queue_.pop_front();
  if (!out.error) ++health_.rx_frames;
  return CanStatus::kOk;
}

void MemoryCanNode::set_filters(const std::vector<CanFilter>& filters) {
  std::lock_guard lock(mutex_);
  filters_ = filters;
}

CanBusHealth MemoryCanNode::health() const {
  std::lock_guard lock(mutex_);
  return health_;
}

std::size_t MemoryCanNode::pending() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

}  // namespace sleipnir::drivers
