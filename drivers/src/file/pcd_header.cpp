#include "pcd_header.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "header_words.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::file::detail {
namespace {

constexpr std::size_t kMaxPcdHeaderLines = 64;
/// The header's line words, as this check accepts them (PCL also takes
/// COLUMNS for FIELDS, and any word that starts with one of them).
constexpr std::array<std::string_view, 10> kHeaderWords = {
    "VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

/// Whether PCL's reader takes a line whose first word is `word` as a header line.
bool pcl_reads_as_header(const std::string& word) {
  if (word.rfind("COLUMNS", 0) == 0) return true;
  return std::any_of(kHeaderWords.begin(), kHeaderWords.end(),
                     [&](std::string_view key) { return word.rfind(key, 0) == 0; });
}
/// The largest cloud a header may ask for: 512 MiB, some 33 million points
/// of x, y, z and a colour (a scan of a bin has a few hundred thousand).
constexpr long long kMaxCloudBytes = 512LL << 20;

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
    // PCL skips an empty line, but ends its header at a line of blanks
    // alone (" ", or a CRLF file's "\r"), and then read the points of a
    // cloud without fields through a null pointer (fuzz_pcd's find).
    if (line.empty()) continue;
    const auto w = words(line);
    if (w.empty()) fail("a line of blanks only in the header");
    if (w[0][0] == '#') continue;
    if (std::find(kHeaderWords.begin(), kHeaderWords.end(), w[0]) == kHeaderWords.end()) {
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
  // PCL's reader does not stop at DATA: it reads on, skipping empty lines
  // and comments, and takes any line that starts with a header word as the
  // header again, up to the first line that does not (fuzz_pcd's find: a
  // FIELDS line after DATA renamed the fields, and PCL copied x, y and z
  // from past the end of each point). Such a line is refused here.
  for (std::size_t after = 0;; ++after) {
    if (after == kMaxPcdHeaderLines) fail("only empty or comment lines after DATA");
    if (!std::getline(in, line)) break;
    if (line.empty()) continue;
    const auto w = words(line);
    if (w.empty()) break;  // PCL stops at a blank line that is not empty
    if (w[0][0] == '#') continue;
    if (pcl_reads_as_header(w[0]))
      fail("a header line after DATA (\"" + line.substr(0, 40) + "\")");
    break;
  }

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
  long long point_bytes = 0, point_values = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const long long size = to_count(sizes[i], "SIZE", where);
    if (size != 1 && size != 2 && size != 4 && size != 8)
      fail("SIZE " + sizes[i] + " is not 1, 2, 4 or 8");
    if (types[i] != "F" && types[i] != "I" && types[i] != "U")
      fail("TYPE " + types[i] + " is not F, I or U");
    // PCL has no 1- or 2-byte float (pcl::getFieldType gives -1), and a
    // field of COUNT 0 has no values to read.
    if (types[i] == "F" && size != 4 && size != 8)
      fail("a TYPE F field is SIZE 4 or 8, not " + sizes[i]);
    const long long count = to_count(counts[i], "COUNT", where);
    if (count == 0) fail("COUNT 0 for field " + fields[i].substr(0, 20) + "; a field has values");
    // Products of header numbers are checked: a hostile header overflows them.
    long long field_bytes = 0;
    if (__builtin_mul_overflow(size, count, &field_bytes) ||
        __builtin_add_overflow(point_bytes, field_bytes, &point_bytes) ||
        __builtin_add_overflow(point_values, count, &point_values))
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
  // PCL allocates the whole cloud from the header before it reads a point
  // (fuzz_pcd's find: a COUNT of 1.7 billion asked for 2.4 GB): the header
  // may ask for no more than the body can hold, and no more than kMaxCloudBytes.
  long long cloud_bytes = 0;
  if (__builtin_mul_overflow(points, point_bytes, &cloud_bytes) || cloud_bytes > kMaxCloudBytes)
    fail("the header asks for " + std::to_string(points) + " point(s) of " +
         std::to_string(point_bytes) + " bytes, more than " + std::to_string(kMaxCloudBytes >> 20) +
         " MiB");
  const long long body_bytes =
      static_cast<long long>(std::filesystem::file_size(path)) - data_offset;
  if (data[0] == "binary" && body_bytes < cloud_bytes)
    fail("the binary body is shorter than " + std::to_string(points) + " points");
  // Each ASCII value takes a character at least.
  if (data[0] == "ascii" && body_bytes < points * point_values)
    fail("the ASCII body is shorter than " + std::to_string(points) + " points of " +
         std::to_string(point_values) + " values");
}

}  // namespace pickcell::file::detail
