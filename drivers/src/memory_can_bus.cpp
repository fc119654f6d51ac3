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

void MemoryCanNetwork::deliver(const MemoryCanNode* from, CanFrame frame) {
  frame.timestamp_s = clock_.now_s();
  std::lock_guard lock(mutex_);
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
  if (!is_valid(frame) || frame.error) return CanStatus::invalid;
  {
    std::lock_guard lock(mutex_);
    if (health_.bus_off) return CanStatus::bus_off;
    ++health_.tx_frames;
  }
  net_.deliver(this, frame);
  return CanStatus::ok;
}

CanStatus MemoryCanNode::receive(CanFrame& out, double /*timeout_s*/) {
  std::lock_guard lock(mutex_);
  if (queue_.empty()) return CanStatus::timeout;
  out = queue_.front();
  queue_.pop_front();
  if (!out.error) ++health_.rx_frames;
  return CanStatus::ok;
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
