#pragma once
// websocketpp on standalone asio, C++11 standard library only (no Boost). The
// target waco_rosbridge_websocketpp defines ASIO_STANDALONE and
// _WEBSOCKETPP_CPP11_STL_; this header checks they reached every includer.
#if !defined(ASIO_STANDALONE) || !defined(_WEBSOCKETPP_CPP11_STL_)
#error "link waco_rosbridge_websocketpp: ASIO_STANDALONE and _WEBSOCKETPP_CPP11_STL_ must be defined"
#endif

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace waco::rosbridge {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
}  // namespace waco::rosbridge
