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

std::optional<std::pair<fs::path, fs::path>> StaticFiles::resolve(const std::string& path) const {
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
  return std::pair{candidate, real};
}

namespace {

std::int64_t mtime_ns(const struct stat& info) {
  return static_cast<std::int64_t>(info.st_mtim.tv_sec) * 1000000000 + info.st_mtim.tv_nsec;
}

bool same_file(const struct stat& info, dev_t device, ino_t inode, std::int64_t mtime,
               std::uintmax_t size) {
  return info.st_dev == device && info.st_ino == inode && mtime_ns(info) == mtime &&
         static_cast<std::uintmax_t>(info.st_size) == size;
}

}  // namespace

std::optional<StaticFiles::Cached> StaticFiles::load(const std::string& path) const {
  const auto resolved = resolve(path);
  if (!resolved) return std::nullopt;
  const auto& [candidate, file] = *resolved;
  struct stat info {};
  if (::stat(file.c_str(), &info) != 0) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream body;
  body << in.rdbuf();
  Cached entry;
  entry.device = info.st_dev;
  entry.inode = info.st_ino;
  entry.mtime_ns = mtime_ns(info);
  entry.size = static_cast<std::uintmax_t>(info.st_size);
  entry.stat_path = candidate.string();
  entry.real_path = file.string();
  entry.body = std::make_shared<const std::string>(body.str());
  std::ostringstream etag;
  etag << '"' << std::hex << info.st_size << '-' << entry.mtime_ns << '"';
  entry.etag = etag.str();
  entry.last_modified = http_date(info.st_mtim.tv_sec);
  return entry;
}

std::optional<Response> StaticFiles::serve(const Request& request, const std::string& path) {
  std::optional<Cached> entry;
  {
    std::lock_guard lock(mutex_);
    const auto it = cache_.find(path);
    if (it != cache_.end()) entry = it->second;
  }
  if (entry) {
    // The path must still lead to the same file: a changed file, or a path
    // swapped for a symlink to somewhere else, is resolved again.
    struct stat info {};
    if (::stat(entry->stat_path.c_str(), &info) != 0 ||
        !same_file(info, entry->device, entry->inode, entry->mtime_ns, entry->size)) {
      entry.reset();
    }
  }
  if (!entry) {
    entry = load(path);
    if (!entry) return std::nullopt;
    if (entry->size <= kCacheLimitBytes) {
      std::lock_guard lock(mutex_);
      cache_[path] = *entry;
    }
  }
  Response response{http::status::ok, request.version()};
  response.set(http::field::content_type, mime_type(entry->real_path));
  response.set(http::field::etag, entry->etag);
  response.set(http::field::last_modified, entry->last_modified);
  // The console's files change with a deployment: revalidate every time.
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  const auto match = request.find(http::field::if_none_match);
  if (match != request.end() && match->value() == entry->etag) {
    response.result(http::status::not_modified);
    return response;
  }
  if (request.method() == http::verb::head) {
    response.content_length(entry->size);
    return response;
  }
  response.body() = *entry->body;
  response.prepare_payload();
  return response;
}

}  // namespace pickcell::server
