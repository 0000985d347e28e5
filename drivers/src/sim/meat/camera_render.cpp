#include "pickcell/drivers/sim/meat/camera_render.hpp"

#include <algorithm>
#include <limits>

namespace pickcell::sim {

CameraFrame render_capture(const MeatPiece& top, const SurfaceSampling& sampling,
                           const Vec3& box_center_m, double t_s, std::mt19937_64& rng) {
  CameraFrame frame;
  frame.t_s = t_s;
  frame.cloud_base = sample_piece_surface(top.shape, top.X_base_piece, sampling, rng);
  constexpr int kCols = 160;
  constexpr int kRows = 120;
  constexpr double kCameraHeight_m = 1.5;
  constexpr double kPixel_m = 0.005;
  frame.depth_m =
      cv::Mat(kRows, kCols, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  frame.rgb = cv::Mat(kRows, kCols, CV_8UC3, cv::Scalar(40, 40, 40));
  for (const auto& p : frame.cloud_base) {
    const int c = static_cast<int>((p.x() - box_center_m.x()) / kPixel_m) + kCols / 2;
    const int r = static_cast<int>((p.y() - box_center_m.y()) / kPixel_m) + kRows / 2;
    if (c < 0 || r < 0 || c >= kCols || r >= kRows) continue;
    frame.depth_m.at<float>(r, c) = static_cast<float>(kCameraHeight_m - p.z());
    const auto shade = static_cast<unsigned char>(
        std::clamp(120.0 + 2000.0 * (p.z() - top.X_base_piece.translation().z()), 0.0, 255.0));
    frame.rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<unsigned char>(shade * 0.7),
                                              static_cast<unsigned char>(shade * 0.7), shade);
  }
  return frame;
}

}  // namespace pickcell::sim
