#pragma once
// The web console's files, served from one root folder: MIME types by
// extension, an ETag (size and modification time) with 304 answers, index.html
// for a folder, and nothing outside the root (no "..", encoded or not, and no
// symlink that leads out). Small files are kept in memory while unchanged.

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "pickcell/server/http/http_types.hpp"

namespace pickcell::server {

class StaticFiles {
 public:
  /// Throws IoError if the root is not a folder.
  explicit StaticFiles(const std::filesystem::path& root);
  /// The response for a GET/HEAD of `path` (already percent-decoded), or
  /// nothing if no file is there (the caller answers 404).
  std::optional<Response> serve(const Request& request, const std::string& path);
  const std::filesystem::path& root() const { return root_; }

 private:
  struct Cached {
    std::filesystem::file_time_type mtime;
    std::uintmax_t size = 0;
    std::string etag;
    std::string last_modified;
    std::shared_ptr<const std::string> body;
  };
  std::optional<std::filesystem::path> resolve(const std::string& path) const;
  std::filesystem::path root_;
  std::mutex mutex_;
  std::map<std::string, Cached> cache_;
};

/// The Content-Type for a file name.
std::string_view mime_type(const std::filesystem::path& file);

}  // namespace pickcell::server
