#pragma once
// The meat cell's 3D camera as the files its own software writes: many 3D
// cameras (Photoneo, Zivid, ...) come with a capture application that saves
// each scan as a PLY or PCD file in a folder. This adapter watches the folder
// with inotify and, on capture(), takes the first cloud finished after the
// request (closed after writing, or renamed into the folder, and then quiet
// for settle_s), so a file half written or left from an earlier scan is never
// a capture. The cloud is moved
// into the base frame by the configured X_base_camera, cropped to the box,
// and cut to its top-most piece: the Euclidean cluster (PCL) with the highest
// median height.
//
// What is supported: .ply and .pcd files with x, y, z in metres, in the
// camera frame; one scan per file. A file that is not a valid cloud is
// counted and reads as a fault, never a crash; the next good one captures.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>

#include "pickcell/core/geometry.hpp"
#include "pickcell/core/ports/camera.hpp"
#include "pickcell/core/ports/cell_clock.hpp"

namespace pickcell::drivers {

/// The settings of a `folder` 3D camera.
struct FolderCameraConfig {
  std::filesystem::path folder;
  Pose X_base_camera = Pose::Identity();  ///< hand-eye calibration
  /// The box's inside, base frame: points outside it (walls, floor around,
  /// the gripper) are dropped before the top piece is found.
  Eigen::AlignedBox3d box_base_m{Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1)};
  double cluster_tolerance_m = 0.01;  ///< neighbours closer than this are one piece
  std::size_t min_piece_points = 50;
  double capture_timeout_s = 3.0;
  /// A finished file is read once nothing has written to it for this long.
  double settle_s = 0.05;
  std::uintmax_t max_file_bytes = 256u << 20;
};

/// Throws InvalidInput naming the field (JSON pointer below the device) of the
/// first bad setting.
void validate(const FolderCameraConfig& config);

struct FolderCameraCounters {
  std::uint64_t captures = 0;
  std::uint64_t rejected_files = 0;  ///< not a valid cloud, or too large
  std::uint64_t empty = 0;           ///< a valid cloud with no piece in the box
};

class FolderCloudCamera : public Camera {
 public:
  FolderCloudCamera(FolderCameraConfig config, const CellClock& clock);
  ~FolderCloudCamera() override;

  CameraFrame capture() override;

  FolderCameraCounters counters() const { return counters_; }
  /// Why the last rejected file was rejected (for the console).
  const std::string& last_rejection() const { return last_rejection_; }

 protected:
  void on_configure() override;
  void on_deactivate() override;

 private:
  void close_watch();
  FolderCameraConfig config_;
  const CellClock& clock_;
  int inotify_ = -1;
  FolderCameraCounters counters_;
  std::string last_rejection_;
};

}  // namespace pickcell::drivers
