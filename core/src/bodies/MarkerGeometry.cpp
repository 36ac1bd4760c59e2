#include "pamc/core/bodies/MarkerGeometry.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"

#include <Eigen/Geometry>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

namespace pamc::core {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct Value {
  std::string text;
  int line = 0;
};

double parseDouble(const Value& v, const std::string& where) {
  double out = 0.0;
  const char* begin = v.text.data();
  const char* end = begin + v.text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  if (v.text.empty() || ec != std::errc() || ptr != end || !std::isfinite(out))
    throw InputError(where + ": line " + std::to_string(v.line) + ": expected a finite number, got \"" + v.text + "\"");
  return out;
}

int parseInt(const Value& v, const std::string& where) {
  int out = 0;
  const char* begin = v.text.data();
  const char* end = begin + v.text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  if (v.text.empty() || ec != std::errc() || ptr != end)
    throw InputError(where + ": line " + std::to_string(v.line) + ": expected an integer, got \"" + v.text + "\"");
  return out;
}

// "fiducial12" -> 12
std::optional<int> fiducialIndex(const std::string& section) {
  const std::string prefix = "fiducial";
  if (section.size() <= prefix.size() || section.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  int index = 0;
  const char* begin = section.data() + prefix.size();
  const char* end = section.data() + section.size();
  const auto [ptr, ec] = std::from_chars(begin, end, index);
  if (ec != std::errc() || ptr != end || index < 0) return std::nullopt;
  return index;
}

}  // namespace

std::string geometryDefect(const MarkerGeometry& g) {
  const auto n = g.fiducials_mm.size();
  if (n < 3 || n > 6) return "count must be 3 to 6 fiducials, got " + std::to_string(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!g.fiducials_mm[i].allFinite()) return "fiducial" + std::to_string(i) + " has a non-finite coordinate";
  double longest = 0.0;
  std::size_t a = 0, b = 1;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = (g.fiducials_mm[i] - g.fiducials_mm[j]).norm();
      if (d < 1.0)
        return "fiducial" + std::to_string(i) + " and fiducial" + std::to_string(j) + " are closer than 1 mm";
      if (d > longest) longest = d, a = i, b = j;
    }
  const Eigen::Vector3d axis = (g.fiducials_mm[b] - g.fiducials_mm[a]).normalized();
  double off_line = 0.0;
  for (const Eigen::Vector3d& p : g.fiducials_mm)
    off_line = std::max(off_line, (p - g.fiducials_mm[a]).cross(axis).norm());
  if (off_line < 1.0) return "all fiducials lie on one line, so the body has no defined orientation";
  return {};
}

MarkerGeometry parseGeometryIni(const std::string& text, const std::string& source) {
  // section -> key -> value; the line of each section header for messages.
  std::map<std::string, std::map<std::string, Value>> sections;
  std::map<std::string, int> section_line;
  std::string current;
  std::istringstream in(text);
  std::string raw;
  int line_number = 0;
  while (std::getline(in, raw)) {
    ++line_number;
    const auto comment = raw.find(';');
    const std::string line = trim(comment == std::string::npos ? raw : raw.substr(0, comment));
    if (line.empty()) continue;
    const std::string at = source + ": line " + std::to_string(line_number);
    if (line.front() == '[') {
      if (line.back() != ']' || line.size() < 3) throw InputError(at + ": malformed section header \"" + line + "\"");
      current = lower(trim(line.substr(1, line.size() - 2)));
      if (section_line.contains(current)) throw InputError(at + ": section [" + current + "] appears twice");
      section_line[current] = line_number;
      sections[current];
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw InputError(at + ": expected key=value or [section], got \"" + line + "\"");
    const std::string key = lower(trim(line.substr(0, eq)));
    if (key.empty()) throw InputError(at + ": empty key");
    auto& keys = sections[current];
    if (keys.contains(key)) throw InputError(at + ": key \"" + key + "\" appears twice in [" + current + "]");
    keys[key] = Value{trim(line.substr(eq + 1)), line_number};
  }

  if (!sections.contains("geometry")) throw InputError(source + ": no [geometry] section");
  const auto& geometry = sections["geometry"];
  const std::string gwhere = source + ": [geometry]";
  const auto need = [&](const std::map<std::string, Value>& keys, const std::string& key, const std::string& where,
                        int header_line) -> const Value& {
    const auto it = keys.find(key);
    if (it == keys.end())
      throw InputError(where + " (line " + std::to_string(header_line) + "): missing key \"" + key + "\"");
    return it->second;
  };
  const int header = section_line["geometry"];
  const Value& count_value = need(geometry, "count", gwhere, header);
  const int count = parseInt(count_value, source);
  if (count < 3 || count > 6)
    throw InputError(source + ": line " + std::to_string(count_value.line) + ": count must be 3 to 6, got " +
                     std::to_string(count));
  MarkerGeometry g;
  const Value& id_value = need(geometry, "id", gwhere, header);
  g.id = parseInt(id_value, source);
  if (g.id <= 0)
    throw InputError(source + ": line " + std::to_string(id_value.line) + ": id must be positive, got " + id_value.text);

  for (const auto& [name, line] : section_line) {
    const auto index = fiducialIndex(name);
    if (index && *index >= count)
      throw InputError(source + ": line " + std::to_string(line) + ": [" + name + "] but count=" +
                       std::to_string(count));
  }
  for (int i = 0; i < count; ++i) {
    const std::string name = "fiducial" + std::to_string(i);
    if (!sections.contains(name))
      throw InputError(source + ": count=" + std::to_string(count) + " but there is no [" + name + "] section");
    const auto& keys = sections[name];
    const std::string where = source + ": [" + name + "]";
    Eigen::Vector3d p;
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) p[k] = parseDouble(need(keys, axes[k], where, section_line[name]), source);
    g.fiducials_mm.push_back(p);
  }
  if (const std::string defect = geometryDefect(g); !defect.empty()) throw InputError(source + ": " + defect);
  return g;
}

MarkerGeometry readGeometryIni(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the geometry file");
  std::ostringstream text;
  text << in.rdbuf();
  return parseGeometryIni(text.str(), path.string());
}

std::string geometryIniText(const MarkerGeometry& g) {
  if (const std::string defect = geometryDefect(g); !defect.empty()) throw InputError("geometry: " + defect);
  std::ostringstream out;
  out << std::setprecision(17);
  out << "[geometry]\ncount=" << g.fiducials_mm.size() << "\nid=" << g.id << "\n";
  for (std::size_t i = 0; i < g.fiducials_mm.size(); ++i)
    out << "[fiducial" << i << "]\nx=" << g.fiducials_mm[i].x() << "\ny=" << g.fiducials_mm[i].y()
        << "\nz=" << g.fiducials_mm[i].z() << "\n";
  return out.str();
}

void writeGeometryIni(const std::filesystem::path& path, const MarkerGeometry& geometry) {
  writeFileAtomically(path, geometryIniText(geometry));
}

}  // namespace pamc::core
