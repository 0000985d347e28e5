// Idle and hostile connections over real loopback sockets: the first-byte
// and keep-alive timeouts give silent sockets' slots back, the cap per client
// address keeps one client from taking them all, and a client at another
// address is served meanwhile. Linux routes all of 127/8 to loopback, so a
// client socket bound to 127.0.0.2 is a second address.

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>

#include "pickcell/server/http/connection_slots.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using test::http::verb;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// A blocking connection from `source` (a loopback address) to the server.
class SourcedClient {
 public:
  SourcedClient(const std::string& source, unsigned short port) : socket_(io_) {
    socket_.open(test::tcp::v4());
    socket_.bind(test::tcp::endpoint(test::net::ip::make_address(source), 0));
    socket_.connect(test::tcp::endpoint(test::net::ip::make_address("127.0.0.1"), port));
    const timeval timeout{10, 0};  // a hang fails the test instead of blocking it
    setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  test::HttpResponse get(const std::string& target) {
    test::http::write(socket_, test::make_request(verb::get, target));
    return read();
  }
  test::HttpResponse read() {
    test::http::response_parser<test::http::string_body> parser;
    test::http::read(socket_, buffer_, parser);
    return parser.release();
  }
  void write_raw(const std::string& bytes) { test::net::write(socket_, test::net::buffer(bytes)); }
  /// Blocks until the server closes the connection; true if it did (EOF or
  /// reset) rather than send something or leave it open past the timeout.
  bool closed_by_server() {
    char byte;
    test::beast::error_code ec;
    socket_.read_some(test::net::buffer(&byte, 1), ec);
    return ec == test::net::error::eof || ec == test::net::error::connection_reset;
  }

 private:
  test::net::io_context io_;
  test::tcp::socket socket_;
  test::beast::flat_buffer buffer_;
};

/// An attacker's silent sockets from one address: opened, never written to,
/// and opened again whenever the server closes or refuses one.
class IdleHorde {
 public:
  IdleHorde(const std::string& source, unsigned short port, std::size_t count)
      : source_(source), port_(port), fds_(count, -1) {
    for (int& fd : fds_) fd = open_one();
  }
  ~IdleHorde() {
    for (int fd : fds_)
      if (fd >= 0) ::close(fd);
  }
  /// Reopens up to `at_most` of the sockets the server has closed, going
  /// round the horde; returns how many. A trickle rather than all at once:
  /// a burst of a thousand connects is a connection flood, which is not what
  /// this horde stands for (nor what a per-address cap can stop).
  std::size_t reopen_closed(std::size_t at_most) {
    std::size_t reopened = 0;
    for (std::size_t looked = 0; looked < fds_.size() && reopened < at_most; ++looked) {
      int& fd = fds_[next_];
      next_ = (next_ + 1) % fds_.size();
      pollfd p{fd, POLLIN | POLLRDHUP, 0};
      if (fd >= 0 && ::poll(&p, 1, 0) == 0) continue;  // still open and quiet
      if (fd >= 0) ::close(fd);
      fd = open_one();
      ++reopened;
    }
    return reopened;
  }

 private:
  int open_one() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in from{};
    from.sin_family = AF_INET;
    inet_pton(AF_INET, source_.c_str(), &from.sin_addr);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port_);
    inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
        ::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
      if (fd >= 0) ::close(fd);
      return -1;
    }
    return fd;
  }

  std::string source_;
  unsigned short port_;
  std::vector<int> fds_;
  std::size_t next_ = 0;
};

/// The horde's sockets, the server's side of them and the test's own need
/// more descriptors than a default soft limit of 1024.
void raise_open_file_limit(rlim_t wanted) {
  rlimit limit{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &limit), 0);
  if (limit.rlim_cur >= wanted) return;
  limit.rlim_cur = std::min(wanted, limit.rlim_max);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &limit), 0);
  ASSERT_GE(limit.rlim_cur, wanted) << "the hard limit on open files is too low for this test";
}

/// The default limits: 512 connections, 64 per address, 2 s to the headers.
class ConnectionLimits : public test::ServerTest {};

/// Latencies in ms, sorted, of `count` health checks from 127.0.0.2, each on
/// a new connection (as a plant monitor's), 15 ms apart; `between` runs after
/// each. Every answer must be 200.
std::vector<double> probe_health(unsigned short port, int count,
                                 const std::function<void()>& between) {
  std::vector<double> latencies_ms;
  for (int i = 0; i < count; ++i) {
    const auto sent = Clock::now();
    SourcedClient monitor("127.0.0.2", port);
    const auto health = monitor.get("/api/v1/health");
    latencies_ms.push_back(seconds_since(sent) * 1000);
    EXPECT_EQ(health.result_int(), 200) << "request " << i << ": " << health.body();
    if (health.result_int() != 200) break;
    between();
    std::this_thread::sleep_for(std::chrono::milliseconds(15));
  }
  std::sort(latencies_ms.begin(), latencies_ms.end());
  return latencies_ms;
}

double p99_of(const std::vector<double>& sorted) { return sorted[sorted.size() * 99 / 100]; }

TEST_F(ConnectionLimits, AThousandIdleSocketsFromOneAddressDoNotStarveAnother) {
  raise_open_file_limit(4096);
  // The reference: the same checks on the same server, without the horde.
  // This machine's own scheduling delays (it is shared) show in both.
  const auto quiet = probe_health(port(), 200, [] {});

  // The checks again beside the horde, over more than the first-byte
  // timeout, so that its sockets time out, are reopened, and fill their
  // slots again.
  IdleHorde horde("127.0.0.1", port(), 1000);
  std::size_t reopened = 0;
  const auto start = Clock::now();
  const auto attacked = probe_health(port(), 200, [&] { reopened += horde.reopen_closed(25); });
  const double spent_s = seconds_since(start);
  ASSERT_EQ(attacked.size(), 200u);
  std::printf(
      "health from 127.0.0.2 beside 1000 idle sockets from 127.0.0.1: p50 %.2f ms, p99 %.2f ms, "
      "max %.2f ms over %.1f s (the horde reopened %zu sockets); without the horde: p50 %.2f "
      "ms, p99 %.2f ms\n",
      attacked[100], p99_of(attacked), attacked.back(), spent_s, reopened, quiet[100],
      p99_of(quiet));
  EXPECT_GT(spent_s, 2.5);    // past the first-byte timeout, with the horde renewed
  EXPECT_GT(reopened, 900u);  // the server refused or closed (nearly) all of them
  // 50 ms (the goal), plus whatever the machine itself adds to the reference.
  EXPECT_LE(p99_of(attacked), 50.0 + p99_of(quiet));
}

TEST_F(ConnectionLimits, ASilentConnectionIsClosedAfterTheFirstByteTimeout) {
  SourcedClient silent("127.0.0.1", port());
  const auto start = Clock::now();
  EXPECT_TRUE(silent.closed_by_server());
  const double waited = seconds_since(start);
  EXPECT_GT(waited, 1.7);  // 2 s, less the connect-to-accept slack
  EXPECT_LT(waited, 4.0);  // long before the 10 s read timeout
}

TEST_F(ConnectionLimits, HeadersInTimeLeaveTheBodyTheWholeReadTimeout) {
  SourcedClient slow("127.0.0.1", port());
  const std::string body = R"({"username": "admin", "password": "wrong"})";
  slow.write_raw(
      "POST /api/v1/login HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
      "application/json\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(2600));  // past the first-byte timeout
  slow.write_raw(body);
  EXPECT_EQ(slow.read().result_int(), 401);
}

class KeepAlive : public test::ServerTest {
 protected:
  void adjust(server::ServerConfig& config) const override {
    config.limits.keep_alive_timeout_s = 0.5;
  }
};

TEST_F(KeepAlive, AnIdleKeepAliveConnectionIsClosedAfterTheKeepAliveTimeout) {
  SourcedClient client("127.0.0.1", port());
  const auto first = client.get("/api/v1/health");
  ASSERT_EQ(first.result_int(), 200);
  ASSERT_TRUE(first.keep_alive());
  // Within the timeout the connection is reused.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(client.get("/api/v1/health").result_int(), 200);
  const auto start = Clock::now();
  EXPECT_TRUE(client.closed_by_server());
  const double waited = seconds_since(start);
  EXPECT_GT(waited, 0.3);
  EXPECT_LT(waited, 1.5);  // well before the 2 s first-byte and 10 s read timeouts
}

class PerAddressCap : public test::ServerTest {
 protected:
  void adjust(server::ServerConfig& config) const override {
    config.limits.max_connections = 8;
    config.limits.max_connections_per_address = 3;
  }
};

TEST_F(PerAddressCap, OneAddressGetsItsShareAndTheRestGetServiceUnavailable) {
  std::vector<std::unique_ptr<SourcedClient>> mine;
  for (int i = 0; i < 3; ++i) {
    mine.push_back(std::make_unique<SourcedClient>("127.0.0.1", port()));
    ASSERT_EQ(mine.back()->get("/api/v1/health").result_int(), 200);
  }
  SourcedClient fourth("127.0.0.1", port());
  const auto busy = fourth.read();  // answered without a request, then closed
  EXPECT_EQ(busy.result_int(), 503);
  EXPECT_EQ(busy[test::http::field::content_type], "application/problem+json");
  EXPECT_EQ(busy["X-Frame-Options"], "DENY");
  EXPECT_EQ(json_of(busy)["status"], 503);

  // Other addresses still have their own shares, up to the global cap.
  std::vector<std::unique_ptr<SourcedClient>> others;
  for (const char* source : {"127.0.0.2", "127.0.0.2", "127.0.0.3", "127.0.0.3", "127.0.0.4"}) {
    others.push_back(std::make_unique<SourcedClient>(source, port()));
    EXPECT_EQ(others.back()->get("/api/v1/health").result_int(), 200) << source;
  }
  SourcedClient past_global("127.0.0.5", port());  // 8 open: the server is full
  EXPECT_EQ(past_global.read().result_int(), 503);

  // A closed connection gives its address's slot back.
  mine.pop_back();
  bool served = false;
  for (int attempt = 0; attempt < 200 && !served; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    try {
      SourcedClient again("127.0.0.1", port());
      served = again.get("/api/v1/health").result_int() == 200;
    } catch (const std::exception&) {
      // refused (and closed) before the request was written
    }
  }
  EXPECT_TRUE(served);
}

TEST(ConnectionSlotsTest, CountPerAddressIpv6PerSlash64AndGiveSlotsBack) {
  using boost::asio::ip::make_address;
  auto slots = std::make_shared<server::ConnectionSlots>(6, 2);
  auto a = slots->admit(make_address("2001:db8::1"));
  auto b = slots->admit(make_address("2001:db8::ffff:2"));
  const auto c = slots->admit(make_address("2001:db8::3"));  // the same /64 as a and b
  EXPECT_TRUE(a.slot && b.slot);
  EXPECT_FALSE(c.slot);
  EXPECT_THAT(c.refusal, ::testing::HasSubstr("2001:db8::/64"));
  EXPECT_TRUE(slots->admit(make_address("2001:db8:0:1::1")).slot);  // freed again at once
  // An IPv4 client is one address, whether it comes mapped into IPv6 or not.
  auto d = slots->admit(make_address("::ffff:10.0.0.1"));
  auto e = slots->admit(make_address("10.0.0.1"));
  EXPECT_TRUE(d.slot && e.slot);
  EXPECT_EQ(slots->open_from(make_address("10.0.0.1")), 2u);
  EXPECT_FALSE(slots->admit(make_address("10.0.0.1")).slot);
  // The global cap holds over all addresses.
  auto f = slots->admit(make_address("10.0.0.2"));
  auto g = slots->admit(make_address("10.0.0.3"));
  EXPECT_TRUE(f.slot && g.slot);
  EXPECT_EQ(slots->open(), 6u);
  const auto full = slots->admit(make_address("10.0.0.4"));
  EXPECT_FALSE(full.slot);
  EXPECT_THAT(full.refusal, ::testing::HasSubstr("the cap is 6"));
  // Dropping the last copy of a slot gives it back, to its address and overall.
  auto copy = a.slot;
  a.slot.reset();
  EXPECT_EQ(slots->open(), 6u);
  copy.reset();
  EXPECT_EQ(slots->open(), 5u);
  EXPECT_EQ(slots->open_from(make_address("2001:db8::42")), 1u);
  EXPECT_TRUE(slots->admit(make_address("2001:db8::42")).slot);
}

}  // namespace
}  // namespace pickcell
