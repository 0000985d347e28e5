#include "pickcell/drivers/folder_camera/folder_cloud_camera.hpp"

#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>

#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/file/cloud_file.hpp"
#include "top_piece.hpp"

namespace pickcell::drivers {
namespace {

using Steady = std::chrono::steady_clock;

bool is_cloud_file(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto ends = [&](std::string_view ext) {
    return name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0;
  };
  return ends(".ply") || ends(".pcd");
}

/// What the inotify descriptor held: the cloud files finished (closed after
/// writing, or moved in) and those still being written to, in order.
struct FolderEvents {
  std::vector<std::string> finished;
  std::vector<std::string> written;
};

FolderEvents folder_events(int fd, int timeout_ms) {
  FolderEvents events;
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return events;
  alignas(inotify_event) std::array<char, 16384> buffer;
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n <= 0) break;
    for (ssize_t at = 0; at < n;) {
      const auto* event = reinterpret_cast<const inotify_event*>(buffer.data() + at);
      if (event->len > 0 && is_cloud_file(event->name)) {
        if (event->mask & (IN_CLOSE_WRITE | IN_MOVED_TO)) events.finished.emplace_back(event->name);
        if (event->mask & IN_MODIFY) events.written.emplace_back(event->name);
      }
      at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
    }
  }
  return events;
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

void validate(const FolderCameraConfig& c) {
  if (c.folder.empty()) throw InvalidInput("folder is required", "/folder");
  if (!(c.cluster_tolerance_m >= 1e-4 && c.cluster_tolerance_m <= 0.2))
    throw InvalidInput("cluster_tolerance_m must be 0.0001 to 0.2", "/cluster_tolerance_m");
  if (c.min_piece_points < 3 || c.min_piece_points > 10'000'000)
    throw InvalidInput("min_piece_points must be 3 to 10000000", "/min_piece_points");
  if (!(c.capture_timeout_s >= 0.01 && c.capture_timeout_s <= 60.0))
    throw InvalidInput("capture_timeout_s must be 0.01 to 60", "/capture_timeout_s");
  if (!((c.box_base_m.max() - c.box_base_m.min()).minCoeff() > 0.0))
    throw InvalidInput("the box's max must be above its min on every axis", "/box_base_m");
  if (!(c.settle_s >= 0.0 && c.settle_s <= 5.0))
    throw InvalidInput("settle_s must be 0 to 5", "/settle_s");
  if (c.max_file_bytes < 1)
    throw InvalidInput("max_file_bytes must be positive", "/max_file_bytes");
}

FolderCloudCamera::FolderCloudCamera(FolderCameraConfig config, const CellClock& clock)
    : Camera("camera"), config_(std::move(config)), clock_(clock) {
  validate(config_);
}

FolderCloudCamera::~FolderCloudCamera() { close_watch(); }

void FolderCloudCamera::close_watch() {
  if (inotify_ >= 0) ::close(inotify_);
  inotify_ = -1;
}

void FolderCloudCamera::on_configure() {
  close_watch();
  if (!std::filesystem::is_directory(config_.folder))
    throw IoError(config_.folder.string() + " is not a folder");
  inotify_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (inotify_ < 0) throw IoError(std::string("inotify: ") + std::strerror(errno));
  if (::inotify_add_watch(inotify_, config_.folder.c_str(),
                          IN_CLOSE_WRITE | IN_MOVED_TO | IN_MODIFY) < 0) {
    const int error = errno;
    close_watch();
    throw IoError("cannot watch " + config_.folder.string() + ": " + std::strerror(error));
  }
}

void FolderCloudCamera::on_deactivate() {}

CameraFrame FolderCloudCamera::capture() {
  CameraFrame frame;
  frame.t_s = clock_.now_s();
  if (!active() || inotify_ < 0) {
    frame.status = PortStatus::kNotActive;
    return frame;
  }
  // What was finished before this request is an earlier scan.
  folder_events(inotify_, 0);
  const auto duration = [](double s) {
    return std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(s));
  };
  const Steady::time_point end = Steady::now() + duration(config_.capture_timeout_s);
  std::optional<std::string> name;
  Steady::time_point settled;
  // A finished file is taken once it has been quiet for settle_s: some
  // writers (PCL's binary PLY among them) close the header and reopen the
  // file for the data.
  for (;;) {
    const Steady::time_point now = Steady::now();
    const Steady::time_point until = name ? std::min(settled, end) : end;
    if (now >= until) break;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - now);
    const FolderEvents events = folder_events(inotify_, static_cast<int>(left.count()) + 1);
    if (!events.finished.empty()) {
      name = events.finished.back();  // the newest of a burst
      settled = Steady::now() + duration(config_.settle_s);
    } else if (name && contains(events.written, *name)) {
      settled = Steady::now() + duration(config_.settle_s);
    }
  }
  if (!name) {
    frame.status = PortStatus::kTimeout;
    return frame;
  }
  const std::filesystem::path path = config_.folder / *name;
  frame.t_s = clock_.now_s();
  Points scan;
  try {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(path, ec);
    if (ec || bytes > config_.max_file_bytes)
      throw InvalidInput(path.string() + ": larger than " + std::to_string(config_.max_file_bytes) +
                         " bytes, or gone");
    scan = file::read_cloud_file(path);
  } catch (const Error& e) {
    ++counters_.rejected_files;
    last_rejection_ = e.what();
    frame.status = PortStatus::kFault;
    return frame;
  }
  folder_camera::TopPieceSettings settings;
  settings.X_base_camera = config_.X_base_camera;
  settings.box_base_m = config_.box_base_m;
  settings.cluster_tolerance_m = config_.cluster_tolerance_m;
  settings.min_piece_points = config_.min_piece_points;
  frame.cloud_base = folder_camera::top_piece(scan, settings);
  ++counters_.captures;
  if (frame.cloud_base.empty()) ++counters_.empty;
  return frame;
}

}  // namespace pickcell::drivers
