#pragma once
// Point-cloud files through PCL: PCD (ascii or binary) and PLY, xyz in metres.
// The file's format is chosen by its extension.

#include <filesystem>

#include "pickcell/core/point_cloud.hpp"

namespace pickcell::file {

/// The encodings a cloud can be written in.
enum class CloudEncoding { kAscii, kBinary };

/// Reads the x, y, z fields of a .pcd or .ply file. Throws IoError when the file
/// cannot be read and InvalidInput for an unsupported extension or a file that
/// is not a valid cloud of that format. NaN points are kept: sanitize_cloud drops them.
Points read_cloud_file(const std::filesystem::path& path);

/// Writes a .pcd or .ply file. Throws IoError on failure.
void write_cloud_file(const std::filesystem::path& path, const Points& points,
                      CloudEncoding encoding = CloudEncoding::kBinary);

}  // namespace pickcell::file
