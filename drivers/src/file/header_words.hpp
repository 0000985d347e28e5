#pragma once
// The PCD and PLY header readers' tokenizer. Private to drivers/src/file.

#include <sstream>
#include <string>
#include <vector>

namespace pickcell::file::detail {

/// A header line's words, split at white space.
inline std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

}  // namespace pickcell::file::detail
