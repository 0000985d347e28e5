#pragma once
// Grey camera frames from image files (PNG, PGM, BMP, TIFF, JPEG: what OpenCV
// decodes), for the food cell's `pickcell vision` and its tests.

#include <filesystem>
#include <opencv2/core.hpp>

namespace pickcell::file {

/// The largest image file read (a 20-megapixel 8-bit frame, uncompressed, and more).
inline constexpr std::uintmax_t kMaxImageFileBytes = 64u << 20;
/// The largest frame decoded, per side.
inline constexpr int kMaxImageSidePx = 8192;

/// Reads an 8-bit image as grey (colour is converted, luminance-weighted).
/// Throws IoError when the file cannot be read, and InvalidInput when it is
/// too large, not an image OpenCV decodes, or not of 8-bit depth.
cv::Mat read_grey_image(const std::filesystem::path& path);

/// Writes `grey` as a PNG. Throws IoError on failure.
void write_png(const std::filesystem::path& path, const cv::Mat& grey);

}  // namespace pickcell::file
