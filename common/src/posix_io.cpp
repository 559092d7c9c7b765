#include "waco/common/posix_io.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace waco::common {

namespace {

std::string Errno() { return std::strerror(errno); }

sockaddr_in ToSockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(e.port));
  const std::string host = e.host == "localhost" ? "127.0.0.1" : e.host;
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1)
    throw std::invalid_argument("'" + e.host + "' is not an IPv4 address");
  return a;
}

int BoundPort(int fd) {
  sockaddr_in a{};
  socklen_t len = sizeof(a);
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return ntohs(a.sin_port);
}

int PollMs(double timeout_s) {
  if (!(timeout_s > 0)) return 0;
  return static_cast<int>(std::min(std::ceil(timeout_s * 1e3), 3.6e6));
}

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
  }
  throw std::invalid_argument("baud rate " + std::to_string(baud) +
                              " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600");
}

void MakeRaw(int fd, int baud, const std::string& name) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) throw std::runtime_error(name + ": not a serial line: " + Errno());
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  const speed_t s = BaudConstant(baud);
  cfsetispeed(&t, s);
  cfsetospeed(&t, s);
  if (tcsetattr(fd, TCSANOW, &t) != 0) throw std::runtime_error(name + ": cannot set raw mode: " + Errno());
}

}  // namespace

Endpoint Endpoint::Parse(const std::string& text, const std::string& what) {
  const auto colon = text.rfind(':');
  Endpoint e;
  try {
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument("no ':'");
    e.host = text.substr(0, colon);
    std::size_t used = 0;
    e.port = std::stoi(text.substr(colon + 1), &used);
    if (used != text.size() - colon - 1 || e.port < 0 || e.port > 65535) throw std::invalid_argument("bad port");
    (void)ToSockaddr(e);
  } catch (const std::exception&) {
    throw std::invalid_argument(what + ": '" + text + "' is not HOST:PORT (an IPv4 address and a port 0..65535)");
  }
  return e;
}

std::string Endpoint::ToString() const { return host + ":" + std::to_string(port); }

Fd::~Fd() { Close(); }

Fd& Fd::operator=(Fd&& o) noexcept {
  if (this != &o) {
    Close();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

void Fd::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

int WaitReadable(int fd, double timeout_s) {
  pollfd p{fd, POLLIN, 0};
  int r;
  do r = ::poll(&p, 1, PollMs(timeout_s));
  while (r < 0 && errno == EINTR);
  if (r < 0) return -1;
  if (r == 0) return 0;
  if (p.revents & POLLIN) return 1;
  return -1;   // POLLHUP / POLLERR / POLLNVAL without data
}

UdpSocket UdpSocket::Bind(const Endpoint& local) {
  UdpSocket s;
  s.fd_ = Fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!s.fd_.valid()) throw std::runtime_error("UDP " + local.ToString() + ": socket: " + Errno());
  const sockaddr_in a = ToSockaddr(local);
  if (::bind(s.fd_.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0)
    throw std::runtime_error("UDP " + local.ToString() + ": cannot bind: " + Errno());
  const int rcvbuf = 4 << 20;   // a VLP-16 sends 0.9 MB/s: room for a reader's hiccup
  ::setsockopt(s.fd_.get(), SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  s.port_ = BoundPort(s.fd_.get());
  return s;
}

UdpSocket UdpSocket::Unbound() {
  UdpSocket s;
  s.fd_ = Fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!s.fd_.valid()) throw std::runtime_error("UDP socket: " + Errno());
  return s;
}

bool UdpSocket::SendTo(const Endpoint& to, const void* data, std::size_t n) {
  sockaddr_in a{};
  try {
    a = ToSockaddr(to);
  } catch (const std::exception& e) {
    error_ = e.what();
    return false;
  }
  const ssize_t sent = ::sendto(fd_.get(), data, n, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  if (sent == static_cast<ssize_t>(n)) return true;
  error_ = "sendto " + to.ToString() + ": " + Errno();
  return false;
}

long UdpSocket::Receive(void* buf, std::size_t cap, double timeout_s, Endpoint* from) {
  const int w = WaitReadable(fd_.get(), timeout_s);
  if (w <= 0) {
    if (w < 0) error_ = "UDP socket closed";
    return w;
  }
  sockaddr_in a{};
  socklen_t len = sizeof(a);
  const ssize_t n = ::recvfrom(fd_.get(), buf, cap, MSG_TRUNC, reinterpret_cast<sockaddr*>(&a), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return 0;
    error_ = "recvfrom: " + Errno();
    return -1;
  }
  if (from) {
    char host[INET_ADDRSTRLEN] = {0};
    inet_ntop(AF_INET, &a.sin_addr, host, sizeof(host));
    *from = Endpoint{host, ntohs(a.sin_port)};
  }
  return static_cast<long>(n);   // an empty datagram reads as a timeout: it carries nothing
}

long Stream::Read(void* buf, std::size_t cap, double timeout_s) {
  const int w = WaitReadable(fd_.get(), timeout_s);
  if (w == 0) return 0;
  if (w < 0) {
    error_ = name_ + ": the other end is gone";
    return -1;
  }
  const ssize_t n = ::read(fd_.get(), buf, cap);
  if (n > 0) return static_cast<long>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  error_ = name_ + (n == 0 ? ": closed by the other end" : ": " + Errno());
  return -1;
}

bool Stream::WriteAll(const void* data, std::size_t n, double timeout_s) {
  const auto* p = static_cast<const char*>(data);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (n > 0) {
    const ssize_t w = ::write(fd_.get(), p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && (errno == EAGAIN || errno == EINTR) && std::chrono::steady_clock::now() < deadline) {
      pollfd q{fd_.get(), POLLOUT, 0};
      ::poll(&q, 1, 10);
      continue;
    }
    error_ = name_ + ": write: " + (w < 0 ? Errno() : "stalled");
    return false;
  }
  return true;
}

Stream OpenSerial(const std::string& path, int baud) {
  (void)BaudConstant(baud);   // a bad rate is refused before the device is touched
  Fd fd(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) throw std::runtime_error(path + ": cannot open serial line: " + Errno());
  MakeRaw(fd.get(), baud, path);
  return Stream(std::move(fd), path);
}

PseudoTerminal PseudoTerminal::Open(const std::string& symlink) {
  PseudoTerminal pt;
  Fd master(::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!master.valid() || ::grantpt(master.get()) != 0 || ::unlockpt(master.get()) != 0)
    throw std::runtime_error("pseudo-terminal: cannot open: " + Errno());
  char name[128] = {0};
  if (::ptsname_r(master.get(), name, sizeof(name)) != 0)
    throw std::runtime_error("pseudo-terminal: no slave name: " + Errno());
  pt.slave_path_ = name;
  // Raw on the slave side too, so the line discipline neither echoes nor edits.
  pt.slave_keepalive_ = Fd(::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!pt.slave_keepalive_.valid()) throw std::runtime_error(std::string(name) + ": cannot open: " + Errno());
  MakeRaw(pt.slave_keepalive_.get(), 115200, name);
  pt.fd_ = std::move(master);
  pt.name_ = std::string("pty ") + name;
  if (!symlink.empty()) {
    ::unlink(symlink.c_str());
    if (::symlink(name, symlink.c_str()) != 0)
      throw std::runtime_error(symlink + ": cannot link to " + name + ": " + Errno());
    pt.symlink_ = symlink;
  }
  return pt;
}

PseudoTerminal::~PseudoTerminal() {
  if (!symlink_.empty() && fd_.valid()) ::unlink(symlink_.c_str());
}

TcpListener TcpListener::Bind(const Endpoint& local) {
  TcpListener l;
  l.fd_ = Fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!l.fd_.valid()) throw std::runtime_error("TCP " + local.ToString() + ": socket: " + Errno());
  const int one = 1;
  ::setsockopt(l.fd_.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  const sockaddr_in a = ToSockaddr(local);
  if (::bind(l.fd_.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0 || ::listen(l.fd_.get(), 4) != 0)
    throw std::runtime_error("TCP " + local.ToString() + ": cannot listen: " + Errno());
  l.port_ = BoundPort(l.fd_.get());
  return l;
}

Stream TcpListener::Accept(double timeout_s) {
  if (WaitReadable(fd_.get(), timeout_s) <= 0) return Stream();
  Fd c(::accept4(fd_.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
  if (!c.valid()) return Stream();
  const int one = 1;
  ::setsockopt(c.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return Stream(std::move(c), "TCP :" + std::to_string(port_));
}

Stream TcpConnect(const Endpoint& remote, double timeout_s) {
  const sockaddr_in a = ToSockaddr(remote);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string why;
  do {
    Fd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
    if (fd.valid() && ::connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a)) == 0) {
      const int one = 1;
      ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      ::fcntl(fd.get(), F_SETFL, ::fcntl(fd.get(), F_GETFL) | O_NONBLOCK);
      return Stream(std::move(fd), "TCP " + remote.ToString());
    }
    why = Errno();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < deadline);
  throw std::runtime_error("TCP " + remote.ToString() + ": cannot connect within " + std::to_string(timeout_s) +
                           " s: " + why);
}

}  // namespace waco::common
