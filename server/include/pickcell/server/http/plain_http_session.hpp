#pragma once
// An HTTP session over plain TCP.

#include <array>

#include "pickcell/server/http/http_session.hpp"

namespace pickcell::server {

class PlainHttpSession final : public HttpSession {
 public:
  PlainHttpSession(boost::asio::ip::tcp::socket&& socket, RequestDispatcher& dispatcher,
                   StreamHub& hub, const ServerLimits& limits, std::shared_ptr<void> slot);
  void run() override;

 private:
  boost::beast::tcp_stream& tcp() override { return stream_; }
  void read_header() override;
  void read_body() override;
  void write(bool keep_alive) override;
  void close() override;
  void upgrade(Principal principal) override;
  void drain();

  boost::beast::tcp_stream stream_;
  std::array<char, 4096> scratch_{};
};

}  // namespace pickcell::server
