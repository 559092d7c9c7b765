#include "waco/drivers/io_thread.hpp"

#include <exception>
#include <utility>

namespace waco::drivers {

IoThread::~IoThread() { Stop(); }

void IoThread::Start(std::function<std::string()> loop) {
  stop_ = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    failure_.clear();
  }
  thread_ = std::thread([this, loop = std::move(loop)] { Run(loop); });
}

void IoThread::Stop() { Join(nullptr); }

void IoThread::Stop(std::mutex& mu, std::condition_variable& cv) {
  Join([&] {
    std::lock_guard<std::mutex> lock(mu);
    cv.notify_all();
  });
}

void IoThread::Join(const std::function<void()>& wake) {
  if (!running()) return;
  stop_ = true;
  if (wake) wake();
  thread_.join();
}

std::string IoThread::failure() const {
  std::lock_guard<std::mutex> lock(mu_);
  return failure_;
}

void IoThread::Run(const std::function<std::string()>& loop) {
  std::string failure;
  try {
    failure = loop();
  } catch (const std::exception& e) {
    failure = std::string("driver error: ") + e.what();
  } catch (...) {
    failure = "driver error";
  }
  if (failure.empty()) return;
  std::lock_guard<std::mutex> lock(mu_);
  failure_ = std::move(failure);
}

}  // namespace waco::drivers
