#pragma once
// The headers every answer carries, pages and API alike: the console's code
// comes only from the server itself, no page may frame it (the Stop and Abort
// buttons must not be clickjacked), no content type is sniffed, and no
// address leaks to another site.

#include <string_view>
#include <utility>

#include "pickcell/server/http/http_types.hpp"

namespace pickcell::server {

/// Self only. `img-src data:` is for the page's empty favicon; the console has
/// no inline script or style (uPlot sets element styles through the CSSOM,
/// which style-src does not govern).
inline constexpr std::string_view kContentSecurityPolicy =
    "default-src 'self'; img-src 'self' data:; object-src 'none'; base-uri 'none'; "
    "form-action 'self'; frame-ancestors 'none'";

/// The headers, name and value, in the order they are sent.
inline constexpr std::pair<std::string_view, std::string_view> kSecurityHeaders[] = {
    {"Content-Security-Policy", kContentSecurityPolicy},
    {"X-Frame-Options", "DENY"},
    {"X-Content-Type-Options", "nosniff"},
    // Not no-referrer: under it a browser sends "Origin: null" with its own
    // same-origin POSTs, which an Origin check would then refuse.
    {"Referrer-Policy", "same-origin"},
};

/// Sets them on a response (replacing any of the same name).
inline void set_security_headers(Response& response) {
  for (const auto& [name, value] : kSecurityHeaders) response.set(name, value);
}

}  // namespace pickcell::server
