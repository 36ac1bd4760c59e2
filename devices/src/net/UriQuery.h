#pragma once
// Splits the device URIs of the network drivers, "scheme://host:port?key=value&key=value", with
// errors that name the URI and the part that is wrong. Private to devices/src/net.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pamc::devices::net {

struct ParsedUri {
  std::string host;
  std::uint16_t port = 0;
  std::vector<std::pair<std::string, std::string>> query;
};

// Throws std::invalid_argument. The port may be left out (default_port).
ParsedUri parseUri(const std::string& uri, const std::string& scheme, std::uint16_t default_port);
unsigned long parseUnsigned(const std::string& text, unsigned long max, const std::string& what);
double parseDouble(const std::string& text, const std::string& what);
std::vector<std::string> splitList(const std::string& text);  // comma-separated, empty items dropped

}  // namespace pamc::devices::net
