// Server::Impl: the token (ServerParams::token_file). A client that has not
// authenticated may send only the rosbridge v2 auth op with the token as `mac`;
// anything else, and a wrong token, is refused with a status error, and at
// `max_auth_attempts` refusals or after `auth_timeout_s` the connection is
// closed with code 1008 (policy violation). Network thread.

#include <sstream>
#include <string>

#include "server_impl.hpp"

namespace waco::rosbridge {

namespace {
constexpr double kMsPerS = 1000.0;
}

void Server::Impl::StartAuthDeadline(Session& s, Hdl hdl) {
  const long timeout_ms = static_cast<long>(params_.auth_timeout_s * kMsPerS);
  s.auth_deadline = ws_.set_timer(timeout_ms, [this, hdl](const std::error_code& ec) {
    if (!ec) Guarded([&] { OnAuthDeadline(hdl); });   // ec: cancelled (the client closed)
  });
}

void Server::Impl::OnAuthDeadline(Hdl hdl) {
  auto it = sessions_.find(hdl);
  if (it == sessions_.end() || it->second.authenticated) return;
  std::ostringstream why_text;
  why_text << "not authenticated within auth_timeout_s = " << params_.auth_timeout_s
           << " s: send {\"op\": \"auth\", \"mac\": <token>} first";
  const std::string why = why_text.str();
  ReplyError(hdl, why, nullptr, false, "");
  std::error_code ec;
  ws_.close(hdl, websocketpp::close::status::policy_violation, why, ec);
}

void Server::Impl::Authenticate(Session& s, Hdl hdl, const protocol::Frame& f) {
  if (f.op != "auth")
    return RefuseUnauthenticated(s, hdl, f, "authentication required: the first message must be {\"op\": \"auth\", "
                                            "\"mac\": <token>}, got op '" + f.op + "'");
  const auto mac = f.msg.find("mac");
  if (mac == f.msg.end() || !mac->is_string())
    return RefuseUnauthenticated(s, hdl, f, "auth refused: field 'mac' (the token) must be a string");
  if (!protocol::SameSecret(mac->get<std::string>(), token_))
    return RefuseUnauthenticated(s, hdl, f, "auth refused: wrong token");
  s.authenticated = true;
  if (s.auth_deadline) s.auth_deadline->cancel();
}

void Server::Impl::RefuseUnauthenticated(Session& s, Hdl hdl, const protocol::Frame& f, const std::string& why) {
  ++s.auth_attempts;
  ++auth_refusals_;
  const int left = params_.max_auth_attempts - s.auth_attempts;
  ReplyError(hdl, why + " (" + std::to_string(left) + " of max_auth_attempts = " +
                      std::to_string(params_.max_auth_attempts) + " attempts left)",
             f.id, f.op == "call_service", f.service);
  if (left > 0) return;
  std::error_code ec;
  ws_.close(hdl, websocketpp::close::status::policy_violation,
            "not authenticated after max_auth_attempts = " + std::to_string(params_.max_auth_attempts) + " messages",
            ec);
}

}  // namespace waco::rosbridge
