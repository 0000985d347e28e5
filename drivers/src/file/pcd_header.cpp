#include "pcd_header.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "header_words.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::file::detail {
namespace {

constexpr std::size_t kMaxPcdHeaderLines = 64;

long long to_count(const std::string& text, const std::string& what, const std::string& where) {
  try {
    std::size_t used = 0;
    const long long value = std::stoll(text, &used);
    if (used == text.size() && value >= 0) return value;
  } catch (const std::exception&) {
  }
  throw InvalidInput(where + ": not a valid PCD file (" + what + " \"" + text +
                     "\" is not a non-negative integer)");
}

}  // namespace

void check_pcd_header(const std::filesystem::path& path) {
  const std::string where = path.string();
  auto fail = [&](const std::string& why) -> void {
    throw InvalidInput(where + ": not a valid PCD file (" + why + ")");
  };
  std::ifstream in(path, std::ios::binary);
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::size_t lines = 0;
  bool has_data = false;
  while (lines < kMaxPcdHeaderLines && std::getline(in, line)) {
    ++lines;
    const auto w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    static const char* kKeys[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                  "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(std::begin(kKeys), std::end(kKeys), w[0]) == std::end(kKeys)) {
      fail("unexpected header line \"" + line.substr(0, 40) + "\"");
    }
    header[w[0]] = std::vector<std::string>(w.begin() + 1, w.end());
    if (w[0] == "DATA") {
      has_data = true;
      break;
    }
  }
  if (!has_data) fail("no DATA line in the header");
  const std::streamoff data_offset = in.tellg();

  const auto& fields = header["FIELDS"];
  for (const char* axis : {"x", "y", "z"}) {
    if (std::find(fields.begin(), fields.end(), axis) == fields.end()) {
      fail(std::string("no ") + axis + " field");
    }
  }
  const auto& sizes = header["SIZE"];
  const auto& types = header["TYPE"];
  auto counts = header["COUNT"];
  if (counts.empty()) counts.assign(fields.size(), "1");
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size()) {
    fail("FIELDS, SIZE, TYPE and COUNT differ in length");
  }
  long long point_bytes = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const long long size = to_count(sizes[i], "SIZE", where);
    if (size != 1 && size != 2 && size != 4 && size != 8)
      fail("SIZE " + sizes[i] + " is not 1, 2, 4 or 8");
    if (types[i] != "F" && types[i] != "I" && types[i] != "U")
      fail("TYPE " + types[i] + " is not F, I or U");
    // Products of header numbers are checked: a hostile header overflows them.
    long long field_bytes = 0;
    if (__builtin_mul_overflow(size, to_count(counts[i], "COUNT", where), &field_bytes) ||
        __builtin_add_overflow(point_bytes, field_bytes, &point_bytes))
      fail("COUNT " + counts[i].substr(0, 20) + " is too large");
  }
  if (header["WIDTH"].size() != 1 || header["HEIGHT"].size() != 1) fail("WIDTH or HEIGHT missing");
  const long long width = to_count(header["WIDTH"][0], "WIDTH", where);
  const long long height = to_count(header["HEIGHT"][0], "HEIGHT", where);
  // A zero side leaves PCL indexing rows of an empty cloud (undefined
  // behaviour in pcl::fromPCLPointCloud2), and a cloud without points is no scan.
  if (width == 0 || height == 0) fail("WIDTH and HEIGHT must be at least 1");
  long long points = 0;
  if (__builtin_mul_overflow(width, height, &points)) fail("WIDTH x HEIGHT is too large");
  if (!header["POINTS"].empty()) {
    points = to_count(header["POINTS"][0], "POINTS", where);
    if (points != width * height) fail("POINTS is not WIDTH x HEIGHT");
  }
  const auto& data = header["DATA"];
  if (data.size() != 1 ||
      (data[0] != "ascii" && data[0] != "binary" && data[0] != "binary_compressed")) {
    fail("DATA must be ascii, binary or binary_compressed");
  }
  if (data[0] == "binary") {
    const auto file_size = static_cast<long long>(std::filesystem::file_size(path));
    long long body_bytes = 0;
    if (__builtin_mul_overflow(points, point_bytes, &body_bytes) ||
        file_size - data_offset < body_bytes) {
      fail("the binary body is shorter than " + std::to_string(points) + " points");
    }
  }
}

}  // namespace pickcell::file::detail
