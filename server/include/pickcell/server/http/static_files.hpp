#pragma once
// The web console's files, served from one root folder: MIME types by
// extension, an ETag (size and modification time) with 304 answers, index.html
// for a folder, and nothing outside the root (no "..", encoded or not, and no
// symlink that leads out). Small files are kept in memory while unchanged.

#include <sys/types.h>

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

 private:
  /// A resolved, read file; valid while the request path still stats to the
  /// same file (device, inode, size, modification time).
  struct Cached {
    dev_t device = 0;
    ino_t inode = 0;
    std::int64_t mtime_ns = 0;
    std::uintmax_t size = 0;
    std::string stat_path;  ///< the request path under the root (index.html added), unresolved
    std::string real_path;
    std::string etag;
    std::string last_modified;
    std::shared_ptr<const std::string> body;
  };
  /// The unresolved candidate under the root and its real path, if it is a
  /// file inside the root.
  std::optional<std::pair<std::filesystem::path, std::filesystem::path>> resolve(
      const std::string& path) const;
  std::optional<Cached> load(const std::string& path) const;
  std::filesystem::path root_;
  std::mutex mutex_;
  std::map<std::string, Cached> cache_;
};

/// The Content-Type for a file name.
std::string_view mime_type(const std::filesystem::path& file);

}  // namespace pickcell::server
