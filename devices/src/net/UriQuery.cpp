#include "UriQuery.h"

#include <cmath>
#include <stdexcept>

namespace pamc::devices::net {

ParsedUri parseUri(const std::string& uri, const std::string& scheme, std::uint16_t default_port) {
  const std::string prefix = scheme + "://";
  if (uri.rfind(prefix, 0) != 0) throw std::invalid_argument(uri + ": expected " + prefix + "host:port");
  std::string rest = uri.substr(prefix.size());
  ParsedUri out;
  out.port = default_port;
  std::string query;
  if (const auto q = rest.find('?'); q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  std::string host = rest;
  if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    host = rest.substr(0, colon);
    out.port = static_cast<std::uint16_t>(parseUnsigned(rest.substr(colon + 1), 65535, uri + ": port"));
    if (out.port == 0) throw std::invalid_argument(uri + ": port must be 1-65535");
  }
  if (host.empty()) throw std::invalid_argument(uri + ": missing host");
  out.host = host;
  std::size_t at = 0;
  while (at < query.size()) {
    std::size_t end = query.find('&', at);
    if (end == std::string::npos) end = query.size();
    const std::string item = query.substr(at, end - at);
    at = end + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument(uri + ": query items are key=value, got \"" + item + "\"");
    out.query.emplace_back(item.substr(0, eq), item.substr(eq + 1));
  }
  return out;
}

unsigned long parseUnsigned(const std::string& text, unsigned long max, const std::string& what) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 9)
    throw std::invalid_argument(what + " must be a whole number, got \"" + text + "\"");
  const unsigned long v = std::stoul(text);
  if (v > max) throw std::invalid_argument(what + " must be at most " + std::to_string(max) + ", got " + text);
  return v;
}

double parseDouble(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v))
    throw std::invalid_argument(what + " must be a number, got \"" + text + "\"");
  return v;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= text.size()) {
    std::size_t end = text.find(',', at);
    if (end == std::string::npos) end = text.size();
    if (end > at) out.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  return out;
}

}  // namespace pamc::devices::net
