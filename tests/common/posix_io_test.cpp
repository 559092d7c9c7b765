// The links' I/O (common/posix_io.hpp): endpoints named in errors, datagrams,
// pseudo-terminals and TCP on loopback, timeouts that return.

#include "waco/common/posix_io.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace waco::common {
namespace {

TEST(Endpoint, ParsesAndNamesBadText) {
  const Endpoint e = Endpoint::Parse("127.0.0.1:2368", "--vlp16-udp");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 2368);
  EXPECT_EQ(e.ToString(), "127.0.0.1:2368");
  for (const char* bad : {"127.0.0.1", ":80", "127.0.0.1:99999", "127.0.0.1:8x", "host.example:80", "1.2.3:4"}) {
    try {
      Endpoint::Parse(bad, "--vlp16-udp");
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& ex) {
      EXPECT_NE(std::string(ex.what()).find("--vlp16-udp: '" + std::string(bad) + "'"), std::string::npos) << ex.what();
    }
  }
}

TEST(UdpSocket, DatagramRoundTripAndTimeout) {
  UdpSocket rx = UdpSocket::Bind({"127.0.0.1", 0});
  ASSERT_GT(rx.port(), 0);
  UdpSocket tx = UdpSocket::Unbound();
  char buf[64];
  EXPECT_EQ(rx.Receive(buf, sizeof(buf), 0.01), 0) << "nothing yet: a timeout, not an error";
  ASSERT_TRUE(tx.SendTo({"127.0.0.1", rx.port()}, "hello", 5));
  Endpoint from;
  ASSERT_EQ(rx.Receive(buf, sizeof(buf), 1.0, &from), 5);
  EXPECT_EQ(std::string(buf, 5), "hello");
  EXPECT_EQ(from.host, "127.0.0.1");
  // A datagram longer than the buffer reports its full size.
  const std::string big(100, 'x');
  ASSERT_TRUE(tx.SendTo({"127.0.0.1", rx.port()}, big.data(), big.size()));
  EXPECT_EQ(rx.Receive(buf, sizeof(buf), 1.0), 100);
}

TEST(UdpSocket, BindingABusyPortNamesIt) {
  UdpSocket a = UdpSocket::Bind({"127.0.0.1", 0});
  try {
    UdpSocket::Bind({"127.0.0.1", a.port()});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(a.port())), std::string::npos) << e.what();
  }
}

TEST(PseudoTerminal, BytesPassBothWaysRawAndTheLinkFollows) {
  const std::string link = ::testing::TempDir() + "/waco_pty_test_link";
  PseudoTerminal pt = PseudoTerminal::Open(link);
  ASSERT_FALSE(pt.slave_path().empty());
  Stream dev = OpenSerial(link, 921600);   // through the symlink
  const unsigned char bytes[] = {0xFA, 0xFF, 0x30, 0x00, 0xD1, '\r', '\n', 0x03};
  ASSERT_TRUE(dev.WriteAll(bytes, sizeof(bytes)));
  unsigned char got[16];
  long n = 0;
  for (int i = 0; i < 100 && n < static_cast<long>(sizeof(bytes)); ++i) {
    const long k = pt.Read(got + n, sizeof(got) - n, 0.05);
    if (k > 0) n += k;
  }
  ASSERT_EQ(n, static_cast<long>(sizeof(bytes))) << "raw: no CR/LF translation, no control characters eaten";
  EXPECT_EQ(0, std::memcmp(got, bytes, sizeof(bytes)));
  ASSERT_TRUE(pt.WriteAll("+\r", 2));
  char back[4];
  long m = 0;
  for (int i = 0; i < 100 && m < 2; ++i) {
    const long k = dev.Read(back + m, sizeof(back) - m, 0.05);
    if (k > 0) m += k;
  }
  EXPECT_EQ(std::string(back, m), "+\r");
}

TEST(OpenSerial, AMissingDeviceIsNamed) {
  try {
    OpenSerial("/dev/no_such_waco_device", 115200);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/no_such_waco_device"), std::string::npos);
  }
  EXPECT_THROW(OpenSerial("/dev/null", 12345), std::invalid_argument) << "not a baud rate";
}

TEST(Tcp, LinesArriveAndAClosedPeerReadsAsGone) {
  TcpListener l = TcpListener::Bind({"127.0.0.1", 0});
  Stream client = TcpConnect({"127.0.0.1", l.port()}, 1.0);
  Stream server = l.Accept(1.0);
  ASSERT_TRUE(server.valid());
  ASSERT_TRUE(server.WriteAll("{}\n", 3));
  char buf[8];
  long n = 0;
  for (int i = 0; i < 100 && n < 3; ++i) {
    const long k = client.Read(buf + n, sizeof(buf) - n, 0.05);
    if (k > 0) n += k;
  }
  EXPECT_EQ(std::string(buf, n), "{}\n");
  server.Close();
  long r = 0;
  for (int i = 0; i < 100 && r == 0; ++i) r = client.Read(buf, sizeof(buf), 0.05);
  EXPECT_EQ(r, -1);
  EXPECT_FALSE(client.error().empty());
}

TEST(Tcp, ConnectingToNobodyGivesUpNamingTheEndpoint) {
  const int port = TcpListener::Bind({"127.0.0.1", 0}).port();   // free again once closed
  try {
    TcpConnect({"127.0.0.1", port}, 0.1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos);
  }
}

}  // namespace
}  // namespace waco::common
