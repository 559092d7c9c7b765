#pragma once
// A raw websocketpp client for the rosbridge tests (and tests/live): connects,
// sends text frames, and collects every frame received (text parsed as JSON,
// binary frames as bytes) for the test to wait on.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

namespace waco::rosbridge::testing {

class WsClient {
 public:
  using Json = nlohmann::json;
  using Client = websocketpp::client<websocketpp::config::asio_client>;

  // Connects to ws://127.0.0.1:port; open() says whether the handshake succeeded.
  explicit WsClient(int port, std::chrono::milliseconds timeout = std::chrono::seconds(5))
      : WsClient(port, {}, timeout) {}
  // The same with extra request headers (e.g. {"Origin", "https://evil.example"}).
  WsClient(int port, const std::map<std::string, std::string>& headers,
           std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    client_.clear_access_channels(websocketpp::log::alevel::all);
    client_.clear_error_channels(websocketpp::log::elevel::all);
    client_.init_asio();
    client_.set_open_handler([this](websocketpp::connection_hdl) { SetState(State::kOpen); });
    client_.set_fail_handler([this](websocketpp::connection_hdl h) { Ended(h, true); });
    client_.set_close_handler([this](websocketpp::connection_hdl h) { Ended(h, false); });
    client_.set_message_handler([this](websocketpp::connection_hdl, Client::message_ptr m) {
      std::lock_guard<std::mutex> lock(mu_);
      if (m->get_opcode() == websocketpp::frame::opcode::binary) binary_.push_back(m->get_payload());
      else received_.push_back(Json::parse(m->get_payload(), nullptr, false));
      cv_.notify_all();
    });
    std::error_code ec;
    auto con = client_.get_connection("ws://127.0.0.1:" + std::to_string(port), ec);
    if (ec) {
      state_ = State::kClosed;
      return;
    }
    for (const auto& [name, value] : headers) con->replace_header(name, value);
    hdl_ = con->get_handle();
    client_.connect(con);
    thread_ = std::thread([this] { client_.run(); });
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, timeout, [this] { return state_ != State::kConnecting; });
  }
  ~WsClient() {
    std::error_code ec;
    if (state() == State::kOpen) client_.close(hdl_, websocketpp::close::status::normal, "bye", ec);
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait_for(lock, std::chrono::seconds(2), [this] { return state_ == State::kClosed; });
    }
    client_.stop();
    if (thread_.joinable()) thread_.join();
  }

  bool open() const { return state() == State::kOpen; }
  bool closed() const { return state() == State::kClosed; }
  int close_code() const { return close_code_; }
  std::string close_reason() const {
    std::lock_guard<std::mutex> lock(mu_);
    return close_reason_;
  }
  // A refused handshake's HTTP status (0 when none was read), status text and body.
  int http_status() const {
    std::lock_guard<std::mutex> lock(mu_);
    return http_status_;
  }
  std::string http_reason() const {
    std::lock_guard<std::mutex> lock(mu_);
    return http_reason_;
  }
  std::string http_body() const {
    std::lock_guard<std::mutex> lock(mu_);
    return http_body_;
  }
  bool WaitClosed(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, timeout, [this] { return state_ == State::kClosed; });
  }

  void SendText(const std::string& text) {
    std::error_code ec;
    client_.send(hdl_, text, websocketpp::frame::opcode::text, ec);
  }
  void Send(const Json& j) { SendText(j.dump()); }
  void SendBinary(const std::string& bytes) {
    std::error_code ec;
    client_.send(hdl_, bytes, websocketpp::frame::opcode::binary, ec);
  }

  // The first received message (removed) matching `pred`, waiting up to `timeout`.
  std::optional<Json> WaitFor(const std::function<bool(const Json&)>& pred,
                              std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    std::unique_lock<std::mutex> lock(mu_);
    std::optional<Json> found;
    cv_.wait_for(lock, timeout, [&] {
      for (auto it = received_.begin(); it != received_.end(); ++it)
        if (pred(*it)) {
          found = *it;
          received_.erase(it);
          return true;
        }
      return false;
    });
    return found;
  }
  // The first binary frame received (removed) whose bytes match `pred` (tests/live).
  std::optional<std::string> WaitForBinary(const std::function<bool(const std::string&)>& pred,
                                           std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    std::unique_lock<std::mutex> lock(mu_);
    std::optional<std::string> found;
    cv_.wait_for(lock, timeout, [&] {
      for (auto it = binary_.begin(); it != binary_.end(); ++it)
        if (pred(*it)) {
          found = std::move(*it);
          binary_.erase(it);
          return true;
        }
      return false;
    });
    return found;
  }
  std::size_t CountBinary() {
    std::lock_guard<std::mutex> lock(mu_);
    return binary_.size();
  }
  std::optional<Json> WaitForOp(const std::string& op, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    return WaitFor([&](const Json& j) { return j.is_object() && j.value("op", "") == op; }, timeout);
  }
  std::size_t CountOp(const std::string& op) {
    std::lock_guard<std::mutex> lock(mu_);
    std::size_t n = 0;
    for (const auto& j : received_) n += j.is_object() && j.value("op", "") == op;
    return n;
  }

 private:
  enum class State { kConnecting, kOpen, kClosed };
  // A refused handshake (`failed`) keeps the HTTP response; a close, its code and reason.
  void Ended(websocketpp::connection_hdl h, bool failed) {
    std::error_code ec;
    auto con = client_.get_con_from_hdl(h, ec);
    if (!ec) {
      std::lock_guard<std::mutex> lock(mu_);
      if (failed) {
        http_status_ = con->get_response_code();
        http_reason_ = con->get_response_msg();
        http_body_ = con->get_response().get_body();
      } else {
        close_code_ = con->get_remote_close_code();
        close_reason_ = con->get_remote_close_reason();
      }
    }
    SetState(State::kClosed);
  }
  void SetState(State s) {
    std::lock_guard<std::mutex> lock(mu_);
    state_ = s;
    cv_.notify_all();
  }
  State state() const {
    std::lock_guard<std::mutex> lock(mu_);
    return state_;
  }

  Client client_;
  websocketpp::connection_hdl hdl_;
  std::thread thread_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  State state_ = State::kConnecting;
  std::atomic<int> close_code_{0};
  std::string close_reason_;
  int http_status_ = 0;
  std::string http_reason_, http_body_;
  std::deque<Json> received_;
  std::deque<std::string> binary_;   // binary frames, as received
};

}  // namespace waco::rosbridge::testing
