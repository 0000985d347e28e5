#pragma once
// A log sink that writes to stderr through a 64 KiB buffer, flushed once a
// second (spdlog::flush_every) and at once for warnings and errors. One line
// per request then costs a copy, not a write() or a wake-up of a log thread:
// either halved the server's throughput under load.

#include <spdlog/sinks/base_sink.h>

#include <cstdio>
#include <mutex>

namespace pickcell::server {

class BufferedStderrSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  BufferedStderrSink() { std::setvbuf(stderr, buffer_, _IOFBF, sizeof buffer_); }
  ~BufferedStderrSink() override { std::fflush(stderr); }

 protected:
  void sink_it_(const spdlog::details::log_msg& message) override {
    spdlog::memory_buf_t line;
    formatter_->format(message, line);
    std::fwrite(line.data(), 1, line.size(), stderr);
  }
  void flush_() override { std::fflush(stderr); }

 private:
  char buffer_[64 * 1024];
};

}  // namespace pickcell::server
