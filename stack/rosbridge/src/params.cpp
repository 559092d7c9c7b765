// ServerParams::Validate and what it checks: loopback hosts, origins, the token file.

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/rosbridge/server.hpp"
#include "websocket.hpp"

namespace waco::rosbridge {

namespace {

constexpr mode_t kGroupOrOthers = S_IRWXG | S_IRWXO;

std::string Mode(mode_t m) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(m & 07777));
  return text;
}

// scheme://host[:port], as a browser sends it: http or https, no path, no
// whitespace, not the opaque "null" origin.
void ValidateOrigin(const std::string& origin) {
  const std::string field = "allowed_origins: '" + origin + "'";
  const auto scheme_end = origin.find("://");
  const std::string scheme = scheme_end == std::string::npos ? "" : origin.substr(0, scheme_end);
  if (scheme != "http" && scheme != "https")
    throw std::invalid_argument(field + ": an origin is http://host[:port] or https://host[:port]");
  const std::string rest = origin.substr(scheme_end + 3);
  const bool bad_char = std::any_of(rest.begin(), rest.end(), [](unsigned char c) {
    return std::isspace(c) || std::iscntrl(c) || c == '/' || c == '*';
  });
  if (rest.empty() || bad_char)
    throw std::invalid_argument(field + ": give scheme://host[:port] exactly as a browser sends it "
                                "(no path, no trailing '/', no wildcard)");
}

void RequireAtLeast(int v, int lo, const char* field) {
  if (v < lo)
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(v) + ": must be >= " + std::to_string(lo));
}

}  // namespace

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost") return true;
  std::error_code ec;
  const asio::ip::address a = asio::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

std::string ReadTokenFile(const std::string& path) {
  const std::string field = "token_file '" + path + "'";
  if (path.empty() || path.front() != '/') throw std::invalid_argument(field + ": must be an absolute path");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::invalid_argument(field + ": cannot be read (no such file?)");
  if (!S_ISREG(st.st_mode)) throw std::invalid_argument(field + ": not a regular file");
  if (st.st_mode & kGroupOrOthers)
    throw std::invalid_argument(field + ": mode " + Mode(st.st_mode) +
                                " lets group or others at the token; make it the owner's alone (chmod 600)");
  std::string text;
  try {
    text = common::ReadInputFile(path, kMaxTokenFileBytes);
  } catch (const std::exception& e) {
    throw std::invalid_argument("token_file: " + std::string(e.what()));
  }
  text = text.substr(0, text.find('\n'));
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  const bool printable =
      std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isprint(c) && c != ' '; });
  if (text.size() < kMinTokenChars || !printable)
    throw std::invalid_argument(field + ": its first line must be a token of at least " +
                                std::to_string(kMinTokenChars) + " printable characters without spaces (got " +
                                std::to_string(text.size()) + (printable ? "" : ", some not printable") + ")");
  return text;
}

void ServerParams::Validate() const {
  if (host.empty()) throw std::invalid_argument("host must not be empty");
  if (port < 0 || port > 65535) throw std::invalid_argument("port = " + std::to_string(port) + ": must be in [0, 65535]");
  for (const std::string& o : allowed_origins) ValidateOrigin(o);
  if (!token_file.empty()) ReadTokenFile(token_file);
  else if (!IsLoopbackHost(host))
    throw std::invalid_argument("token_file: host '" + host +
                                "' is not a loopback address, so clients must authenticate: set token_file to a file "
                                "only its owner can read (chmod 600) holding the token, or bind host 127.0.0.1");
  common::RequirePositive(auth_timeout_s, "auth_timeout_s");
  RequireAtLeast(max_auth_attempts, 1, "max_auth_attempts");
  RequireAtLeast(max_message_bytes, 64, "max_message_bytes");
  RequireAtLeast(max_json_depth, 2, "max_json_depth");
  RequireAtLeast(max_clients, 1, "max_clients");
  RequireAtLeast(max_pending_requests, 1, "max_pending_requests");
  common::RequirePositive(max_messages_per_s, "max_messages_per_s");
  RequireAtLeast(message_burst, 1, "message_burst");
  RequireAtLeast(max_send_buffer_bytes, 1, "max_send_buffer_bytes");
}

}  // namespace waco::rosbridge
