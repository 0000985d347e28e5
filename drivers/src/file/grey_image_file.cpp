#include "pickcell/drivers/file/grey_image_file.hpp"

#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::file {

cv::Mat read_grey_image(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError(name + ": cannot read the image file");
  if (size > kMaxImageFileBytes)
    throw InvalidInput(name + ": the image file is over " +
                       std::to_string(kMaxImageFileBytes >> 20) + " MB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(name + ": cannot read the image file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(name + ": cannot read the image file");
  if (bytes.empty()) throw InvalidInput(name + ": the image file is empty");
  cv::Mat image;
  try {
    // Decoded as it is stored (no conversion), so that a 16-bit frame is
    // refused rather than silently scaled.
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();  // a corrupt file; OpenCV's text stays out of the message
  }
  if (image.empty()) throw InvalidInput(name + ": not an image this tool can decode");
  if (image.cols > kMaxImageSidePx || image.rows > kMaxImageSidePx)
    throw InvalidInput(name + ": the image is over " + std::to_string(kMaxImageSidePx) +
                       " pixels on a side");
  if (image.depth() != CV_8U) throw InvalidInput(name + ": the image must have 8-bit channels");
  cv::Mat grey;
  switch (image.channels()) {
    case 1:
      return image;
    case 3:
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      return grey;
    case 4:
      cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
      return grey;
    default:
      throw InvalidInput(name + ": the image must be grey or colour");
  }
}

void write_png(const std::filesystem::path& path, const cv::Mat& grey) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), grey);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw IoError(path.string() + ": cannot write the PNG file");
}

}  // namespace pickcell::file
