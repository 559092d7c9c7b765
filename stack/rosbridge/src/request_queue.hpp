#pragma once
// The requests clients sent, waiting for the owner's Poll (private to
// waco_rosbridge): bounded, in arrival order over all clients. Thread-safe
// (the network thread pushes, the owner takes).

#include <mutex>
#include <vector>

#include "waco/rosbridge/server.hpp"

namespace waco::rosbridge {

class RequestQueue {
 public:
  explicit RequestQueue(int capacity) : capacity_(capacity) {}
  // Appends; a protocol::ProtocolError when `capacity` requests are waiting
  // (the owner is not polling).
  void Push(Request request);
  std::vector<Request> TakeAll();

 private:
  const int capacity_;
  std::mutex mu_;
  std::vector<Request> queue_;
};

}  // namespace waco::rosbridge
