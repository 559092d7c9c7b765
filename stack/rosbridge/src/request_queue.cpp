#include "request_queue.hpp"

#include <string>
#include <utility>

#include "protocol.hpp"

namespace waco::rosbridge {

void RequestQueue::Push(Request request) {
  std::lock_guard<std::mutex> lock(mu_);
  if (static_cast<int>(queue_.size()) >= capacity_)
    throw protocol::ProtocolError("request queue full (" + std::to_string(capacity_) +
                                  " pending): the robot is not polling; try again later");
  queue_.push_back(std::move(request));
}

std::vector<Request> RequestQueue::TakeAll() {
  std::vector<Request> out;
  std::lock_guard<std::mutex> lock(mu_);
  out.swap(queue_);
  return out;
}

}  // namespace waco::rosbridge
