#pragma once
// Private: a strict check of a PCD file's header before PCL reads it. PCL 1.13's
// PCDReader dereferences unchecked header fields and crashes on malformed files,
// so every file is checked here first and rejected with a message.

#include <filesystem>
#include <string>

namespace pickcell::file::detail {

/// Throws InvalidInput naming the first problem: no DATA line, missing x/y/z
/// fields, inconsistent SIZE/TYPE/COUNT, POINTS ≠ WIDTH × HEIGHT, or a binary
/// body shorter than the header promises.
void check_pcd_header(const std::filesystem::path& path);

}  // namespace pickcell::file::detail
