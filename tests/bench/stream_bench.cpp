// WebSocket fan-out of live vacuum samples: the server's CPU with N clients
// subscribed to "vacuum" against the same cycle with none, and the latency from
// a sample to the client. Target: 500 Hz × 3 cups to 100 clients costs ≤ 10 %
// of one core; p99 sample latency ≤ 50 ms.
//
// With --vacuum iolink the cell's vacuum is a real driver: three Schmalz
// ejectors behind an IO-Link master on Modbus TCP, the fake master
// (tests/fakes/iolink) on loopback in this process, polled at 200 Hz, the rest
// of the cell simulated. Target: p99 from a vacuum sample arriving to its
// WebSocket frame ≤ 30 ms.
//
//   stream_bench [--clients 100] [--seconds 10] [--vacuum sim|iolink]
//
// It starts `pickcell serve` (real-time speed) as a child process, so the CPU
// it reads from /proc is the server's alone.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fakes/iolink/fake_iolink_master.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

namespace {

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// utime + stime of a process, in seconds.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string skip;
  for (int i = 0; i < 11; ++i) fields >> skip;  // fields 3..13
  long utime = 0, stime = 0;
  fields >> utime >> stime;
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

using Headers = std::vector<std::pair<std::string, std::string>>;

http::response<http::string_body> exchange(unsigned short port, http::verb method,
                                           const std::string& target, const std::string& body,
                                           const Headers& headers) {
  net::io_context io;
  beast::tcp_stream stream(io);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::content_type, "application/json");
  for (const auto& [name, value] : headers) req.set(name, value);
  req.body() = body;
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  return res;
}

std::string request(unsigned short port, http::verb method, const std::string& target,
                    const std::string& body, const std::string& token = "") {
  Headers headers;
  if (!token.empty()) headers.emplace_back("Authorization", "Bearer " + token);
  return exchange(port, method, target, body, headers).body();
}

/// An admin API token, as a script gets one: log in (the cookie and its CSRF
/// token; the login answer holds no Bearer secret), then POST /tokens.
std::string admin_token(unsigned short port, const std::string& password) {
  const auto login = exchange(port, http::verb::post, "/api/v1/login",
                              json{{"username", "admin"}, {"password", password}}.dump(), {});
  const std::string set_cookie(login[http::field::set_cookie]);
  const Headers session = {{"Cookie", set_cookie.substr(0, set_cookie.find(';'))},
                           {"X-CSRF-Token", json::parse(login.body())["csrf"]}};
  return json::parse(exchange(port, http::verb::post, "/api/v1/tokens",
                              R"({"name":"stream-bench","role":"admin"})", session)
                         .body())["token"];
}

/// One client: reads frames and records each frame's oldest-sample latency.
class Client : public std::enable_shared_from_this<Client> {
 public:
  Client(net::io_context& io, std::vector<double>& latencies, std::mutex& mutex)
      : ws_(io), latencies_(latencies), mutex_(mutex) {}
  void start(unsigned short port, const std::string& token) {
    ws_.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    ws_.handshake("127.0.0.1", "/api/v1/stream?token=" + token);
    ws_.write(net::buffer(std::string(R"({"subscribe":["vacuum"]})")));
    read();
  }
  void stop() { stopped_ = true; }
  long frames = 0;
  long samples = 0;

 private:
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec || self->stopped_) return;
      const double received = wall_now_s();
      const json frame = json::parse(beast::buffers_to_string(self->buffer_.data()));
      self->buffer_.consume(self->buffer_.size());
      if (frame["topic"] == "vacuum") {
        ++self->frames;
        double span = 0.0;
        for (const auto& cup : frame["cups"]) {
          const std::size_t n = cup["kpa"].size();
          self->samples += static_cast<long>(n);
          span = std::max(span, (n - 1) * cup["dt_s"].get<double>());
        }
        // The oldest sample of the frame was taken `span` before the newest,
        // which the pump sent at wall_s.
        std::lock_guard lock(self->mutex_);
        self->latencies_.push_back(received - frame["wall_s"].get<double>() + span);
      }
      self->read();
    });
  }
  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buffer_;
  std::vector<double>& latencies_;
  std::mutex& mutex_;
  bool stopped_ = false;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1)))];
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 100;
  double seconds = 10.0;
  std::string vacuum = "sim";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--clients") clients = std::stoi(argv[i + 1]);
    if (flag == "--seconds") seconds = std::stod(argv[i + 1]);
    if (flag == "--vacuum") vacuum = argv[i + 1];
  }
  if (vacuum != "sim" && vacuum != "iolink") {
    std::fprintf(stderr, "stream_bench: --vacuum is sim or iolink\n");
    return 2;
  }
  constexpr double kIolinkPollHz = 200.0;
  std::unique_ptr<pickcell::fakes::FakeIolinkMaster> master;
  if (vacuum == "iolink") {
    master = std::make_unique<pickcell::fakes::FakeIolinkMaster>(std::vector<int>{1, 2, 3});
    for (int port : {1, 2, 3}) master->set_seal_pa(port, 60000.0);
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("pickcell-stream-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "bench.db").string();
  // All clients come from 127.0.0.1: lift the cap per address above them.
  const std::string config = (dir / "bench.json").string();
  json config_json = {{"limits", {{"max_connections_per_address", clients + 8}}}};
  if (master) {
    config_json["drivers"] = {{"vacuum",
                               {{"kind", "iolink-modbus"},
                                {"host", "127.0.0.1"},
                                {"port", master->tcp_port()},
                                {"ports", {1, 2, 3}},
                                {"poll_rate_hz", kIolinkPollHz}}}};
  }
  std::ofstream(config) << config_json.dump();
  // The child's environment, made before the fork: with the fake master's
  // thread running, the child calls nothing but dup2, close and exec.
  std::vector<std::string> env_strings = {"PICKCELL_ADMIN_PASSWORD=bench-password",
                                          "SPDLOG_LEVEL=warn"};
  for (char** e = environ; *e; ++e) {
    const std::string_view entry(*e);
    if (!entry.starts_with("PICKCELL_ADMIN_PASSWORD=") && !entry.starts_with("SPDLOG_LEVEL="))
      env_strings.emplace_back(entry);
  }
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out[2];
  if (pipe(out) != 0) return 1;
  const pid_t server = fork();
  if (server == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    execle(PICKCELL_BIN, PICKCELL_BIN, "serve", "--port", "0", "--db", db.c_str(), "--speed", "1",
           "--config", config.c_str(), static_cast<char*>(nullptr), envp.data());
    _exit(127);
  }
  close(out[1]);
  FILE* lines = fdopen(out[0], "r");
  char line[512];
  unsigned port = 0;
  while (port == 0 && fgets(line, sizeof line, lines))
    std::sscanf(line, "pickcell: serving http://127.0.0.1:%u", &port);
  if (port == 0) {
    std::fprintf(stderr, "stream_bench: the server did not start\n");
    return 1;
  }
  const auto p = static_cast<unsigned short>(port);
  const std::string token = admin_token(p, "bench-password");
  request(p, http::verb::post, "/api/v1/cycles", R"({"recipe":"belly-rolling","trials":10000})",
          token);
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the cell is built and running

  auto measure_cpu = [&] {
    const double cpu0 = cpu_seconds(server);
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return (cpu_seconds(server) - cpu0) / wall;
  };
  const double baseline = measure_cpu();

  net::io_context io;
  std::vector<double> latencies;
  std::mutex mutex;
  std::vector<std::shared_ptr<Client>> pool;
  for (int i = 0; i < clients; ++i) {
    pool.push_back(std::make_shared<Client>(io, latencies, mutex));
    pool.back()->start(p, token);
  }
  std::thread reader([&] { io.run(); });
  std::this_thread::sleep_for(std::chrono::seconds(1));
  {
    std::lock_guard lock(mutex);
    latencies.clear();
  }
  long frames0 = 0, samples0 = 0;
  for (const auto& c : pool) frames0 += c->frames, samples0 += c->samples;
  const double loaded = measure_cpu();
  long frames = 0, samples = 0;
  for (const auto& c : pool) frames += c->frames, samples += c->samples;
  std::vector<double> measured;
  {
    std::lock_guard lock(mutex);
    measured = latencies;
  }

  kill(server, SIGTERM);
  waitpid(server, nullptr, 0);
  io.stop();
  reader.join();
  std::filesystem::remove_all(dir);

  const double per_client_frames = (frames - frames0) / seconds / clients;
  const double per_client_samples = (samples - samples0) / seconds / clients;
  if (master) {
    std::printf(
        "stream fan-out: %d clients, %.0f s per phase, a real vacuum driver (iolink-modbus, 3 "
        "ejectors on the fake master, %.0f Hz) in the simulated cell\n",
        clients, seconds, kIolinkPollHz);
  } else {
    std::printf(
        "stream fan-out: %d clients, %.0f s per phase, the cell at real time (500 Hz x 3 cups)\n",
        clients, seconds);
  }
  std::printf("  server CPU, cycle running, no clients:   %6.1f %% of one core\n", 100 * baseline);
  std::printf("  server CPU, cycle running, %3d clients:  %6.1f %% of one core\n", clients,
              100 * loaded);
  std::printf("  fan-out cost:                            %6.1f %% of one core (target <= 10)\n",
              100 * (loaded - baseline));
  std::printf("  per client: %.1f frames/s, %.0f samples/s (sensor rate %.0f/s)\n",
              per_client_frames, per_client_samples, master ? 3 * kIolinkPollHz : 1500.0);
  const double target_ms = master ? 30.0 : 50.0;
  const double p99_ms = 1e3 * percentile(measured, 0.99);
  std::printf(
      "  sample latency: p50 %.1f ms, p99 %.1f ms, max %.1f ms (target p99 <= %.0f: %.2f of it)\n",
      1e3 * percentile(measured, 0.5), p99_ms, 1e3 * percentile(measured, 1.0), target_ms,
      p99_ms / target_ms);
  return 0;
}
