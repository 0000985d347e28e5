#include "pickcell/drivers/file/cloud_file.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <fstream>

#include "pcd_header.hpp"
#include "pickcell/core/errors.hpp"
#include "ply_header.hpp"

namespace pickcell::file {
namespace {

enum class Format { kPcd, kPly };

Format format_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return Format::kPcd;
  if (ext == ".ply") return Format::kPly;
  throw InvalidInput(path.string() + ": unsupported cloud format \"" + ext +
                     "\"; expected .pcd or .ply");
}

}  // namespace

Points read_cloud_file(const std::filesystem::path& path) {
  const Format format = format_of(path);
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw IoError(path.string() + ": cannot open the file for reading");
    if (std::filesystem::is_directory(path)) throw IoError(path.string() + ": is a directory");
  }
  if (format == Format::kPcd) detail::check_pcd_header(path);
  if (format == Format::kPly) detail::check_ply_file(path);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  int status = -1;
  try {
    status = format == Format::kPcd ? pcl::io::loadPCDFile(path.string(), cloud)
                                    : pcl::io::loadPLYFile(path.string(), cloud);
  } catch (const std::exception& e) {
    throw InvalidInput(path.string() + ": not a valid " +
                       (format == Format::kPcd ? std::string("PCD") : std::string("PLY")) +
                       " file (" + e.what() + ")");
  }
  if (status < 0) {
    throw InvalidInput(path.string() + ": not a valid " +
                       (format == Format::kPcd ? std::string("PCD") : std::string("PLY")) +
                       " file with x, y, z fields");
  }
  Points points;
  points.reserve(cloud.size());
  for (const auto& p : cloud) points.emplace_back(p.x, p.y, p.z);
  return points;
}

void write_cloud_file(const std::filesystem::path& path, const Points& points,
                      CloudEncoding encoding) {
  const Format format = format_of(path);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.reserve(points.size());
  for (const auto& p : points) cloud.emplace_back(p.x(), p.y(), p.z());
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  const bool binary = encoding == CloudEncoding::kBinary;
  int status = -1;
  if (format == Format::kPcd) {
    status = binary ? pcl::io::savePCDFileBinary(path.string(), cloud)
                    : pcl::io::savePCDFileASCII(path.string(), cloud);
  } else {
    status = pcl::io::savePLYFile(path.string(), cloud, binary);
  }
  if (status < 0) throw IoError(path.string() + ": cannot write the cloud");
}

}  // namespace pickcell::file
