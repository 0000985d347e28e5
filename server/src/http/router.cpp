#include "pickcell/server/http/router.hpp"

#include "pickcell/core/text_input.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {
namespace {

/// "/a/b/" -> {"a", "b", ""}: the segments after the leading slash.
void split_segments(std::string_view path, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    out.push_back(path.substr(start, end - start));
    start = end + 1;
  }
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::string RequestContext::query_or(const std::string& name, const std::string& fallback) const {
  const auto it = query.find(name);
  return it == query.end() ? fallback : it->second;
}

void Router::add(Route route) {
  std::vector<std::string_view> parts;
  split_segments(route.pattern, parts);
  std::vector<Segment> pattern;
  pattern.reserve(parts.size());
  for (const std::string_view part : parts) {
    const bool parameter = part.size() > 2 && part.front() == '{' && part.back() == '}';
    pattern.push_back({std::string(parameter ? part.substr(1, part.size() - 2) : part), parameter});
  }
  routes_.push_back(std::move(route));
  patterns_.push_back(std::move(pattern));
}

RouteMatch Router::match(http::verb method, const std::string& path) const {
  RouteMatch result;
  std::vector<std::string_view> have;
  split_segments(path, have);
  const auto matches = [&have](const std::vector<Segment>& want) {
    if (want.size() != have.size()) return false;
    for (std::size_t i = 0; i < want.size(); ++i) {
      if (want[i].is_parameter ? have[i].empty() : want[i].text != have[i]) return false;
    }
    return true;
  };
  for (std::size_t r = 0; r < routes_.size(); ++r) {
    const Route& route = routes_[r];
    if (!matches(patterns_[r])) continue;
    result.allowed.push_back(route.method);
    if (route.method == method && !result.route) {
      result.route = &route;
      const std::vector<Segment>& want = patterns_[r];
      for (std::size_t i = 0; i < want.size(); ++i)
        if (want[i].is_parameter) result.params[want[i].text] = std::string(have[i]);
    }
  }
  return result;
}

std::string url_decode(std::string_view text, bool plus_is_space) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%') {
      const int hi = i + 2 < text.size() ? hex_value(text[i + 1]) : -1;
      const int lo = i + 2 < text.size() ? hex_value(text[i + 2]) : -1;
      if (hi < 0 || lo < 0) throw ApiError(http::status::bad_request, "malformed %-escape in URL");
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (plus_is_space && text[i] == '+') {
      out.push_back(' ');
    } else {
      out.push_back(text[i]);
    }
  }
  return out;
}

void split_target(std::string_view target, std::string& path,
                  std::map<std::string, std::string>& query) {
  // Checked before anything else sees them: the decoded path and query reach
  // messages, JSON documents and the log.
  const std::size_t q = target.find('?');
  path = url_decode(target.substr(0, q));
  if (!valid_utf8(path))
    throw ApiError(http::status::bad_request, "the path is not valid UTF-8 once %-decoded");
  if (has_control_bytes(path))
    throw ApiError(http::status::bad_request, "the path holds control characters");
  if (q == std::string_view::npos) return;
  const auto checked = [](std::string text) {
    if (!valid_utf8(text))
      throw ApiError(http::status::bad_request, "the query is not valid UTF-8 once %-decoded");
    return text;
  };
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const std::size_t eq = pair.find('=');
    if (!pair.empty()) {
      query[checked(url_decode(pair.substr(0, eq), true))] =
          eq == std::string_view::npos ? "" : checked(url_decode(pair.substr(eq + 1), true));
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
}

}  // namespace pickcell::server
