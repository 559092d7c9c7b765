#pragma once
// websocketpp for the rosbridge endpoint: the project's WebSocket server
// helpers (waco/rosbridge/websocket_server.hpp: WsServer, Hdl, ListenQuietly,
// RunNetworkThread, RefuseHandshake).
#include "waco/rosbridge/websocket_server.hpp"
