#pragma once
// Checked access to parsed JSON for the core's file readers: every failure throws InputError
// whose message starts with the location, "<file>: samples[3].body_in_world[1][2]: ...".
// Private to the core.

#include "pamc/core/Errors.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>
#include <string>

namespace pamc::core::json_reading {

using nlohmann::json;

[[noreturn]] inline void reject(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

// A short, single-line rendering of a JSON value for error messages.
inline std::string shown(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

// The location of a key below `where`: "file:" + "samples" -> "file: samples",
// "file: samples[3]" + "time" -> "file: samples[3].time".
inline std::string child(const std::string& where, const std::string& key) {
  return where + (where.back() == ':' ? " " : ".") + key;
}

inline const json& member(const json& object, const char* key, const std::string& where) {
  if (!object.is_object()) reject(where, "expected an object, got " + shown(object));
  const auto it = object.find(key);
  if (it == object.end()) reject(child(where, key), "missing key");
  return *it;
}

inline double finiteNumber(const json& value, const std::string& where) {
  if (!value.is_number()) reject(where, "expected a finite number, got " + shown(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) reject(where, "expected a finite number, got " + shown(value));
  return x;
}

inline std::string text(const json& value, const std::string& where) {
  if (!value.is_string()) reject(where, "expected a string, got " + shown(value));
  return value.get<std::string>();
}

// Checks the document's kind; returns the location prefix of its top-level keys ("file:").
inline std::string expectFormat(const json& doc, const char* format, const std::string& source) {
  const std::string top = source + ":";
  if (!doc.is_object()) reject(source, "expected a JSON object at top level, got " + shown(doc));
  const std::string found = text(member(doc, "format", top), child(top, "format"));
  if (found != format)
    reject(child(top, "format"), "expected \"" + std::string(format) + "\", got \"" + found + "\"");
  return top;
}

// Every key of object must be one of known: "<where>.<key>: unknown key" otherwise, so a typo
// never silently falls back to a default.
inline void rejectUnknownKeys(const json& object, const std::set<std::string>& known, const std::string& where) {
  for (const auto& [key, value] : object.items())
    if (!known.contains(key)) reject(child(where, key), "unknown key");
}

}  // namespace pamc::core::json_reading
