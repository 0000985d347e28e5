#include "pickcell/server/http/io_pool.hpp"

#include <spdlog/spdlog.h>

#include "pickcell/core/text_input.hpp"

namespace pickcell::server {

IoPool::IoPool(int threads) {
  for (int i = 0; i < std::max(1, threads); ++i) {
    // Concurrency hint 1: each context is run by one thread only.
    contexts_.push_back(std::make_unique<boost::asio::io_context>(1));
    guards_.push_back(boost::asio::make_work_guard(*contexts_.back()));
  }
}

IoPool::~IoPool() { stop(); }

boost::asio::io_context& IoPool::next() { return *contexts_[next_++ % contexts_.size()]; }

void IoPool::start() {
  for (auto& context : contexts_) {
    threads_.emplace_back([&context] {
      // The last resort for every handler on this thread: an exception that
      // escapes one is logged and the context runs on (run() may be called
      // again after it threw), instead of std::terminate ending the server.
      for (;;) {
        try {
          context->run();
          return;
        } catch (const std::exception& e) {
          spdlog::error("I/O thread: a handler threw: {}", printable(e.what()));
        } catch (...) {
          spdlog::error("I/O thread: a handler threw an exception that is not a std::exception");
        }
      }
    });
  }
}

void IoPool::stop() {
  guards_.clear();
  for (auto& context : contexts_) context->stop();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

}  // namespace pickcell::server
