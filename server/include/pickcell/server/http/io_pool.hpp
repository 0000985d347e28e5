#pragma once
// One io_context per I/O thread, connections dealt out round-robin. A
// connection then lives on one thread, and nothing wakes another thread to
// handle its next read (with one io_context shared by all threads, every
// request crossed threads, which cost half the throughput).

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <memory>
#include <thread>
#include <vector>

namespace pickcell::server {

class IoPool {
 public:
  explicit IoPool(int threads);
  ~IoPool();
  /// The context for the next connection.
  boost::asio::io_context& next();
  /// The first context (timers, the listener).
  boost::asio::io_context& main() { return *contexts_.front(); }
  void start();
  /// Lets the contexts run out of work, then stops what is left and joins.
  void stop();

 private:
  using Guard = boost::asio::executor_work_guard<boost::asio::io_context::executor_type>;
  std::vector<std::unique_ptr<boost::asio::io_context>> contexts_;
  std::vector<Guard> guards_;
  std::vector<std::thread> threads_;
  std::atomic<std::size_t> next_{0};
};

}  // namespace pickcell::server
