#pragma once
// Thin POSIX I/O for the device links: UDP sockets, serial lines (a tty or a
// pseudo-terminal's slave), the master side of a pseudo-terminal, and TCP
// streams on loopback. No protocol lives here: drivers and the device emulator
// put bytes in and take bytes out.
//
// Errors: opening (bind, open, connect) throws std::runtime_error naming the
// endpoint or path and the system's reason. Reads and writes never throw: a
// read returns the number of bytes (0 on timeout), or -1 when the link is gone
// (closed, hung up, an error), with `error()` saying why. Every read waits at
// most its timeout, so an I/O thread can always notice that it should stop.
//
// Threads: one object may be read by one thread and written by another (the
// descriptors are full duplex); two readers or two writers need a lock.

#include <cstddef>
#include <string>

namespace waco::common {

// HOST:PORT, IPv4 dotted quad or "localhost".
struct Endpoint {
  std::string host = "127.0.0.1";
  int port = 0;
  // Parses "HOST:PORT"; throws std::invalid_argument naming `what` and the text.
  static Endpoint Parse(const std::string& text, const std::string& what);
  std::string ToString() const;
};

// A file descriptor that closes itself; movable, not copyable.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd();
  Fd(Fd&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Fd& operator=(Fd&& o) noexcept;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  void Close();

 private:
  int fd_ = -1;
};

// Waits up to `timeout_s` for `fd` to be readable: 1 readable, 0 timeout, -1 error or hang-up.
int WaitReadable(int fd, double timeout_s);

class UdpSocket {
 public:
  UdpSocket() = default;
  // Bound to `local` (port 0: any free port, see port()).
  static UdpSocket Bind(const Endpoint& local);
  // Not bound: for sending only (the system picks the source port).
  static UdpSocket Unbound();
  int port() const { return port_; }
  bool valid() const { return fd_.valid(); }
  bool SendTo(const Endpoint& to, const void* data, std::size_t n);
  // One datagram into `buf` (truncated datagrams report their full size, so a
  // caller can tell a datagram longer than `cap`); 0 on timeout, -1 on error.
  long Receive(void* buf, std::size_t cap, double timeout_s, Endpoint* from = nullptr);
  const std::string& error() const { return error_; }

 private:
  Fd fd_;
  int port_ = 0;
  std::string error_;
};

// A byte stream: a serial line, a pseudo-terminal master, or a TCP connection.
class Stream {
 public:
  Stream() = default;
  explicit Stream(Fd fd, std::string name) : fd_(std::move(fd)), name_(std::move(name)) {}
  bool valid() const { return fd_.valid(); }
  const std::string& name() const { return name_; }
  // Up to `cap` bytes; 0 on timeout, -1 when the other end is gone.
  long Read(void* buf, std::size_t cap, double timeout_s);
  // All `n` bytes or false (the other end is gone, or it stalled past
  // `timeout_s`; with 0 whatever fits now is written and the rest dropped, so a
  // reader that stopped reading cannot stall the writer).
  bool WriteAll(const void* data, std::size_t n, double timeout_s = 1.0);
  const std::string& error() const { return error_; }
  void Close() { fd_.Close(); }

 protected:
  Fd fd_;
  std::string name_;
  std::string error_;
};

// A serial device (or a pseudo-terminal's slave) opened raw: 8N1, no echo, no
// line editing, no flow control, at `baud` (ignored by pseudo-terminals).
Stream OpenSerial(const std::string& path, int baud);

// The master side of a new pseudo-terminal. Its slave's path is what a driver
// opens; `symlink` (if not empty) is made to point to it, replacing an old link.
class PseudoTerminal : public Stream {
 public:
  static PseudoTerminal Open(const std::string& symlink);
  const std::string& slave_path() const { return slave_path_; }
  const std::string& symlink() const { return symlink_; }
  ~PseudoTerminal();
  PseudoTerminal() = default;
  PseudoTerminal(PseudoTerminal&&) = default;
  PseudoTerminal& operator=(PseudoTerminal&&) = default;

 private:
  std::string slave_path_, symlink_;
  Fd slave_keepalive_;   // keeps the line open between driver sessions (no EIO on the master)
};

class TcpListener {
 public:
  static TcpListener Bind(const Endpoint& local);
  int port() const { return port_; }
  // A connection, or an invalid Stream after `timeout_s`.
  Stream Accept(double timeout_s);

 private:
  Fd fd_;
  int port_ = 0;
};

// Connects, retrying until `timeout_s` has passed; throws naming the endpoint.
Stream TcpConnect(const Endpoint& remote, double timeout_s);

}  // namespace waco::common
