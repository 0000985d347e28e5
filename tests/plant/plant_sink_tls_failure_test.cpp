// What the cell's publisher (libmosquitto) and the plant sink (paho) share to
// word a failed connect: the reading of a TLS library's failure text, on
// texts as OpenSSL 3 and libmosquitto 2.0 give them, and the broker URI's
// address with the probe of its port.

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "pickcell/server/plant/broker_address.hpp"
#include "pickcell/server/plant/tls_failure.hpp"

namespace pickcell::server {
namespace {

TEST(TlsFailure, OpenSslTextsAreReadAsWhatTheOperatorCanFix) {
  EXPECT_EQ(classify_tls_failure("error:0A000086:SSL routines::certificate verify failed"),
            TlsFailure::kUntrusted);
  EXPECT_EQ(classify_tls_failure("OpenSSL Error[0]: error:0A000086:SSL routines::certificate "
                                 "verify failed; unable to get local issuer certificate"),
            TlsFailure::kUntrusted);
  EXPECT_EQ(classify_tls_failure("Error: host name verification failed."), TlsFailure::kUntrusted);
  EXPECT_EQ(classify_tls_failure("error:0A00010B:SSL routines::wrong version number"),
            TlsFailure::kNotTls);
  EXPECT_EQ(classify_tls_failure("error:0A0000C6:SSL routines::packet length too long"),
            TlsFailure::kNotTls);
  EXPECT_EQ(classify_tls_failure("error:0A000126:SSL routines::unexpected eof while reading"),
            TlsFailure::kClosedInHandshake);
  EXPECT_EQ(classify_tls_failure("error:0A000418:SSL routines::tlsv1 alert unknown ca"),
            TlsFailure::kOther);
  EXPECT_EQ(classify_tls_failure(""), TlsFailure::kOther);
}

TEST(BrokerAddress, TheUriGivesHostPortAndTls) {
  const BrokerAddress plain = broker_address("tcp://broker.plant");
  EXPECT_EQ(plain.host, "broker.plant");
  EXPECT_EQ(plain.port, 1883);
  EXPECT_FALSE(plain.tls);
  const BrokerAddress tls = broker_address("ssl://10.0.0.7");
  EXPECT_EQ(tls.host, "10.0.0.7");
  EXPECT_EQ(tls.port, 8883);
  EXPECT_TRUE(tls.tls);
  const BrokerAddress v6 = broker_address("ssl://[fd00::7]:18883");
  EXPECT_EQ(v6.host, "fd00::7");
  EXPECT_EQ(v6.port, 18883);
  EXPECT_EQ(broker_address("tcp://[::1]").port, 1883);
  EXPECT_EQ(broker_address("tcp://127.0.0.1:1884").port, 1884);
}

// A listening port is told from a closed one; the silent failure's words
// follow, for each scheme.
TEST(BrokerAddress, TheProbeTellsAListenerFromNone) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor listening(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  const int open_port = listening.local_endpoint().port();
  int closed_port = 0;
  {
    boost::asio::ip::tcp::acceptor closed(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
    closed_port = closed.local_endpoint().port();
  }
  const auto at = [](int port, bool tls) { return BrokerAddress{"127.0.0.1", port, tls}; };
  constexpr std::chrono::milliseconds kTimeout(1000);
  EXPECT_TRUE(port_accepts(at(open_port, false), kTimeout));
  EXPECT_FALSE(port_accepts(at(closed_port, false), kTimeout));
  EXPECT_FALSE(port_accepts(BrokerAddress{"no-such-host.invalid", open_port, false}, kTimeout));
  EXPECT_EQ(silent_connect_failure(at(closed_port, true), kTimeout),
            "unreachable (no broker answers there)");
  EXPECT_NE(
      silent_connect_failure(at(open_port, true), kTimeout).find("is it a plain MQTT listener"),
      std::string::npos);
  EXPECT_NE(silent_connect_failure(at(open_port, false), kTimeout).find("is it a TLS listener"),
            std::string::npos);
}

}  // namespace
}  // namespace pickcell::server
