#include "pickcell/server/http/static_files.hpp"

#include <sys/stat.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>

#include "pickcell/core/errors.hpp"

namespace pickcell::server {
namespace fs = std::filesystem;

namespace {

constexpr std::uintmax_t kCacheLimitBytes = 1 << 20;

std::string http_date(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, "%a, %d %b %Y %H:%M:%S GMT", &tm);
  return buffer;
}

}  // namespace

std::string_view mime_type(const fs::path& file) {
  static const std::map<std::string, std::string_view> types = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".ico", "image/x-icon"},
      {".webp", "image/webp"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
      {".txt", "text/plain; charset=utf-8"},
      {".wasm", "application/wasm"},
  };
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto it = types.find(ext);
  return it == types.end() ? std::string_view("application/octet-stream") : it->second;
}

StaticFiles::StaticFiles(const fs::path& root) {
  std::error_code ec;
  root_ = fs::canonical(root, ec);
  if (ec || !fs::is_directory(root_)) throw IoError(root.string() + ": not a folder of web files");
}

std::optional<fs::path> StaticFiles::resolve(const std::string& path) const {
  // The path is decoded already; a NUL or a ".." segment is refused outright.
  if (path.empty() || path.front() != '/' || path.find('\0') != std::string::npos) return {};
  const fs::path relative = fs::path(path.substr(1)).lexically_normal();
  for (const auto& part : relative)
    if (part == "..") return {};
  fs::path candidate = root_ / relative;
  std::error_code ec;
  if (fs::is_directory(candidate, ec)) candidate /= "index.html";
  // canonical() follows symlinks: what it gives must still lie under the root.
  const fs::path real = fs::canonical(candidate, ec);
  if (ec || !fs::is_regular_file(real, ec)) return {};
  const auto [root_end, unused] =
      std::mismatch(root_.begin(), root_.end(), real.begin(), real.end());
  if (root_end != root_.end()) return {};
  return real;
}

std::optional<Response> StaticFiles::serve(const Request& request, const std::string& path) {
  const auto file = resolve(path);
  if (!file) return std::nullopt;
  struct stat info {};
  if (::stat(file->c_str(), &info) != 0) return std::nullopt;
  const std::string key = file->string();
  Cached entry;
  {
    std::lock_guard lock(mutex_);
    const auto it = cache_.find(key);
    const auto mtime = fs::last_write_time(*file);
    if (it != cache_.end() && it->second.mtime == mtime &&
        it->second.size == static_cast<std::uintmax_t>(info.st_size)) {
      entry = it->second;
    } else {
      std::ifstream in(*file, std::ios::binary);
      if (!in) return std::nullopt;
      std::ostringstream body;
      body << in.rdbuf();
      entry.mtime = mtime;
      entry.size = static_cast<std::uintmax_t>(info.st_size);
      entry.body = std::make_shared<const std::string>(body.str());
      std::ostringstream etag;
      etag << '"' << std::hex << info.st_size << '-' << info.st_mtim.tv_sec << '-'
           << info.st_mtim.tv_nsec << '"';
      entry.etag = etag.str();
      entry.last_modified = http_date(info.st_mtim.tv_sec);
      if (entry.size <= kCacheLimitBytes) cache_[key] = entry;
    }
  }
  Response response{http::status::ok, request.version()};
  response.set(http::field::content_type, mime_type(*file));
  response.set(http::field::etag, entry.etag);
  response.set(http::field::last_modified, entry.last_modified);
  // The console's files change with a deployment: revalidate every time.
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  const auto match = request.find(http::field::if_none_match);
  if (match != request.end() && match->value() == entry.etag) {
    response.result(http::status::not_modified);
    return response;
  }
  if (request.method() == http::verb::head) {
    response.content_length(entry.size);
    return response;
  }
  response.body() = *entry.body;
  response.prepare_payload();
  return response;
}

}  // namespace pickcell::server
