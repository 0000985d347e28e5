// The server's config file: parse with the input limits, then apply over the
// defaults. Only InvalidInput may come out.

#include <cstdint>
#include <string_view>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/json_input.hpp"
#include "pickcell/server/server_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  pickcell::server::ServerConfig config;
  try {
    pickcell::server::apply_config_json(pickcell::parse_json_input(text, "the config file"),
                                        config);
  } catch (const pickcell::InvalidInput&) {
  }
  return 0;
}
