// Fuzz target: rosbridge v2 messages into the operator endpoint's dispatcher,
// without a client socket. A rosbridge::Server (listening on an ephemeral
// loopback port that nobody connects to) declares the operator API as `waco run`
// does (operator_api::Declare);
// each input opens one session (an empty connection handle: replies to it are
// dropped by websocketpp as to a closed connection), hands every line of the
// input to OnMessage as one text frame, closes the session, and the owner side
// takes the queued requests and reads them as the runner does
// (operator_api::ParseCommand, SubmitTaskArgs). OnMessage answers every refused
// frame with a status error itself; the target only sees what escapes it.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "server_impl.hpp"
#include "waco/rosbridge/operator_api.hpp"

namespace waco::rosbridge {

// Server and Server::Impl name it a friend: the frames go to the private
// handlers the network thread calls.
struct ImplFuzzAccess {
  static void Session(Server& server, std::string_view input) {
    Server::Impl& impl = *server.impl_;
    using Message = WsServer::message_ptr::element_type;
    const Hdl hdl;   // expired: sends to it fail with bad_connection
    impl.OnOpen(hdl);
    std::size_t begin = 0;
    while (begin <= input.size()) {
      std::size_t end = input.find('\n', begin);
      if (end == std::string_view::npos) end = input.size();
      auto frame = std::make_shared<Message>(nullptr, websocketpp::frame::opcode::text);
      frame->set_payload(std::string(input.substr(begin, end - begin)));
      impl.OnMessage(hdl, frame);
      begin = end + 1;
    }
    impl.OnClose(hdl);
  }
};

}  // namespace waco::rosbridge

namespace {

// The endpoint of `waco run` with an operator link, on an ephemeral port.
waco::rosbridge::Server& Endpoint() {
  static waco::rosbridge::Server server = [] {
    waco::rosbridge::ServerParams params;
    params.port = 0;
    return waco::rosbridge::Server(params);
  }();
  static const bool declared = [] {
    waco::rosbridge::operator_api::Declare(server);
    return true;
  }();
  (void)declared;
  return server;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  namespace api = waco::rosbridge::operator_api;
  waco::rosbridge::Server& server = Endpoint();
  waco::rosbridge::ImplFuzzAccess::Session(server, waco::fuzz::AsText(data, n));
  for (const waco::rosbridge::Request& r : server.Poll()) {
    api::ParseCommand(r);
    std::string error;
    if (api::IsSubmitTask(r)) api::SubmitTaskArgs(r, &error);
  }
  return 0;
}
