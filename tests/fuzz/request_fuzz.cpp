// The request pipeline without sockets: whole raw requests through Beast's
// parser (with the session's limits) into PickcellServer::dispatch, on a
// server whose listener never runs. "@TOKEN@" in an input becomes an
// engineer's API token, so the corpus reaches the handlers behind the login
// (an engineer may do nearly everything, but not revoke its own token).
// A stream handshake (GET /api/v1/stream with Upgrade) goes through the
// stream's own check instead. A 500 is an exception that no handler maps: it
// aborts, and libFuzzer keeps the input; so does a handshake refusal that is
// not a 4xx.

#include <unistd.h>

#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "pickcell/db/access_store.hpp"
#include "pickcell/server/http/request_dispatcher.hpp"
#include "pickcell/server/pickcell_server.hpp"

namespace {

namespace http = boost::beast::http;
using pickcell::server::PickcellServer;

PickcellServer* server = nullptr;  // never destroyed: libFuzzer exits, it does not return
std::string token;

std::filesystem::path fresh_directory() {
  // tmpfs when there is one: the audit log syncs every mutating request.
  const std::filesystem::path base =
      std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
  const std::filesystem::path dir = base / ("pickcell-fuzz-request-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // libFuzzer ends with exit(): the store and its audit log go then (open
  // files stay readable to the server's threads until the process is gone).
  static std::filesystem::path removed;
  removed = dir;
  std::atexit([] {
    std::error_code ignored;
    std::filesystem::remove_all(removed, ignored);
  });
  return dir;
}

void start_server() {
  setenv("PICKCELL_ADMIN_PASSWORD", "fuzz-admin-password", 1);
  pickcell::server::ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.db = fresh_directory() / "fuzz.db";
  config.web = std::filesystem::path(PICKCELL_SOURCE_DIR) / "web" / "public";
  config.speed = 1.0;  // a started cycle runs in real time, not flat out beside the fuzzer
  config.fast_password_hashing = true;
  {
    pickcell::db::AccessStore access(config.db, pickcell::db::PasswordCost::minimum());
    token = access.create_token("fuzz", pickcell::db::Role::kEngineer).second;
  }
  server = new PickcellServer(config);
}

std::string with_token(std::string text) {
  static const std::string kPlaceholder = "@TOKEN@";
  for (std::size_t at = text.find(kPlaceholder); at != std::string::npos;
       at = text.find(kPlaceholder, at + token.size()))
    text.replace(at, kPlaceholder.size(), token);
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  start_server();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = with_token(std::string(reinterpret_cast<const char*>(data), size));
  // As HttpSession reads: the default limits of ServerLimits.
  http::request_parser<http::string_body> parser;
  parser.header_limit(8 * 1024);
  parser.body_limit(1024 * 1024);
  boost::beast::error_code ec;
  std::size_t used = 0;
  while (!parser.is_done() && used < bytes.size()) {
    const std::size_t n =
        parser.put(boost::asio::buffer(bytes.data() + used, bytes.size() - used), ec);
    if (ec == http::error::need_more) break;
    if (ec) return 0;  // the session answers these with 400/413/431 before any dispatch
    if (n == 0) break;
    used += n;
  }
  if (!parser.is_done()) {
    if (!parser.got_some()) return 0;  // put_eof asserts that something came
    parser.put_eof(ec);                // a body that runs to the end of the connection
    if (ec || !parser.is_done()) return 0;
  }
  // A stream handshake goes to the stream's own check, as HttpSession sends it.
  if (boost::beast::websocket::is_upgrade(parser.get()) &&
      pickcell::server::RequestDispatcher::is_stream_target(parser.get())) {
    auto verdict = server->authorize_stream(parser.get());
    const auto* refusal = std::get_if<pickcell::server::Response>(&verdict);
    if (refusal && (refusal->result_int() < 400 || refusal->result_int() >= 500)) {
      std::fprintf(stderr, "%u for this handshake: %s\n", refusal->result_int(),
                   refusal->body().c_str());
      std::abort();
    }
    return 0;
  }
  const auto response = server->dispatch(parser.get(), "fuzz");
  if (response.result_int() == 500) {
    std::fprintf(stderr, "500 for this request: %s\n", response.body().c_str());
    std::abort();
  }
  return 0;
}
