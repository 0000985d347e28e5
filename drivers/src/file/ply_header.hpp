#pragma once
// Private: a strict check of a PLY file before PCL reads it. PCL 1.13's
// PLYReader builds clouds whose size disagrees with their data from malformed
// headers and then indexes them (found by tests/fuzz fuzz_ply), so every file
// is checked here first and rejected with a message.

#include <filesystem>

namespace pickcell::file::detail {

/// Throws InvalidInput naming the first problem: no "ply" magic or format
/// line, a line that is not comment/obj_info/element/property/end_header, a
/// property outside an element, no vertex element with scalar x, y and z, a
/// list property in the vertex element, or vertex data shorter than the
/// header promises (binary: bytes; ascii: lines of the right number of values).
void check_ply_file(const std::filesystem::path& path);

}  // namespace pickcell::file::detail
