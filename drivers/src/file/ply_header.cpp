#include "ply_header.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "header_words.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::file::detail {
namespace {

constexpr std::size_t kMaxPlyHeaderLines = 256;

/// The size in bytes of a PLY scalar type, 0 if it is none.
int type_bytes(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},  {"uchar", 1},  {"short", 2},   {"ushort", 2}, {"int", 4},   {"uint", 4},
      {"float", 4}, {"double", 8}, {"int8", 1},    {"uint8", 1},  {"int16", 2}, {"uint16", 2},
      {"int32", 4}, {"uint32", 4}, {"float32", 4}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

bool is_number(const std::string& text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [at, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && at == end;
}

}  // namespace

void check_ply_file(const std::filesystem::path& path) {
  const std::string where = path.string();
  auto fail = [&](const std::string& why) -> void {
    throw InvalidInput(where + ": not a valid PLY file (" + why + ")");
  };
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) fail("no \"ply\" first line");

  std::string format;
  bool in_vertex = false;
  bool seen_vertex = false;
  bool ended = false;
  long long vertices = 0;
  std::vector<std::string> properties;  // of the vertex element
  long long vertex_bytes = 0;
  // The binary body of every element, when no list makes its size vary.
  long long element_count = 0;
  long long body_bytes = 0;
  bool variable = false;
  for (std::size_t lines = 1; lines < kMaxPlyHeaderLines && std::getline(in, line); ++lines) {
    const auto w = words(line);
    if (w.empty()) fail("an empty header line");
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      ended = w.size() == 1;
      break;
    }
    if (w[0] == "format") {
      if (!format.empty() || w.size() != 3 || w[2] != "1.0" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        fail("the format must be ascii, binary_little_endian or binary_big_endian 1.0, once");
      format = w[1];
    } else if (w[0] == "element") {
      if (format.empty()) fail("an element before the format line");
      if (w.size() != 3) fail("an element line needs a name and a count");
      long long count = -1;
      const auto [at, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), count);
      if (ec != std::errc() || at != w[2].data() + w[2].size() || count < 0 || count > (1LL << 32))
        fail("element " + w[1].substr(0, 40) + " has no valid count");
      in_vertex = w[1] == "vertex";
      element_count = count;
      if (in_vertex) {
        if (seen_vertex) fail("two vertex elements");
        seen_vertex = true;
        vertices = count;
      } else if (!seen_vertex) {
        fail("the vertex element must come first");
      }
    } else if (w[0] == "property") {
      if (!seen_vertex) fail("a property outside an element");
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5 || type_bytes(w[2]) == 0 || type_bytes(w[3]) == 0)
          fail("a list property needs a count type, a value type and a name");
        if (in_vertex) fail("a list property in the vertex element");
        variable = true;
        continue;
      }
      if (w.size() != 3 || type_bytes(w[1]) == 0) fail("a property needs a scalar type and a name");
      body_bytes += element_count * type_bytes(w[1]);
      if (in_vertex) {
        if (std::find(properties.begin(), properties.end(), w[2]) != properties.end())
          fail("vertex property " + w[2].substr(0, 40) + " twice");
        properties.push_back(w[2]);
        vertex_bytes += type_bytes(w[1]);
      }
    } else {
      fail("unexpected header line \"" + line.substr(0, 40) + "\"");
    }
  }
  if (!ended) fail("no end_header line");
  if (!seen_vertex) fail("no vertex element");
  // PCL indexes the first point of an empty cloud (found by fuzz_ply).
  if (vertices == 0) fail("no vertices");
  for (const char* axis : {"x", "y", "z"}) {
    if (std::find(properties.begin(), properties.end(), axis) == properties.end())
      fail(std::string("no ") + axis + " property");
  }
  if (format == "ascii") {
    // Every vertex on a line of its own, with one number per property.
    for (long long i = 0; i < vertices; ++i) {
      if (!std::getline(in, line)) fail("fewer vertex lines than " + std::to_string(vertices));
      const auto values = words(line);
      if (values.size() != properties.size() ||
          !std::all_of(values.begin(), values.end(), is_number))
        fail("vertex line " + std::to_string(i + 1) + " does not hold " +
             std::to_string(properties.size()) + " numbers");
    }
  } else {
    const std::streamoff data_offset = in.tellg();
    const auto file_size = static_cast<long long>(std::filesystem::file_size(path));
    if (data_offset < 0 || file_size - data_offset < vertices * vertex_bytes)
      fail("the binary body is shorter than " + std::to_string(vertices) + " vertices");
    if (!variable && file_size - data_offset < body_bytes)
      fail("the binary body is shorter than its elements");
  }
}

}  // namespace pickcell::file::detail
