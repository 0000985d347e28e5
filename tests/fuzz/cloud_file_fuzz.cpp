// A cloud file as `pickcell plan --cloud` reads it: the header check, then
// PCL's reader. Built twice, as fuzz_pcd and fuzz_ply (PICKCELL_FUZZ_EXTENSION).
// The input is written to a file on tmpfs, since the readers take paths. Only
// InvalidInput may come out.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/file/cloud_file.hpp"

namespace {

const std::filesystem::path& input_path() {
  static const std::filesystem::path path = [] {
    const std::filesystem::path base =
        std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    return base / ("pickcell-fuzz-" + std::to_string(getpid()) + PICKCELL_FUZZ_EXTENSION);
  }();
  // libFuzzer ends with exit(): the file goes then, not left on the tmpfs.
  static const int removed_at_exit = std::atexit([] {
    std::error_code ignored;
    std::filesystem::remove(input_path(), ignored);
  });
  (void)removed_at_exit;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(input_path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)pickcell::file::read_cloud_file(input_path());
  } catch (const pickcell::InvalidInput&) {
  }
  return 0;
}
