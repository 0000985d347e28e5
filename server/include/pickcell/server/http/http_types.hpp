#pragma once
// The request and response types every handler sees (Beast string bodies).

#include <boost/beast/http.hpp>

namespace pickcell::server {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

}  // namespace pickcell::server
