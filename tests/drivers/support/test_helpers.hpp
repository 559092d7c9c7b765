#pragma once
// What the driver tests share (tests/drivers/*), for drivers whose I/O thread
// runs on its own: bounded waits and the text of an expected exception.
// Included as "drivers/support/test_helpers.hpp" (the tests/ include path of
// waco_test_support).
//
// WaitUntil(done, limit_s) polls `done` every millisecond until it holds or
// `limit_s` seconds (wall clock) have passed; a safety net, not a timing
// assertion. DrainAtLeast drains a driver into `out` the same way.
//
// WhatThrown<E>(f): the what() of the E that f() throws (to check that an error
// names the field, path or endpoint); a test failure and "" when f() returns.
//
// Locked(mu, f): f() under `mu`, e.g. changing how a fake device answers while
// its thread runs.

#include <gtest/gtest.h>

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace waco::test {

template <class F>
bool WaitUntil(F done, double limit_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

// Appends what `driver.Drain` delivers to `out` until `out` holds at least `n` items.
template <class Driver, class T>
bool DrainAtLeast(Driver& driver, std::vector<T>& out, std::size_t n, double limit_s = 5.0) {
  return WaitUntil(
      [&] {
        driver.Drain(out);
        return out.size() >= n;
      },
      limit_s);
}

template <class E, class F>
std::string WhatThrown(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

template <class F>
void Locked(std::mutex& mu, F f) {
  std::lock_guard<std::mutex> lock(mu);
  f();
}

}  // namespace waco::test
