#include "pamc/devices/EventLog.h"

#include "pamc/core/Errors.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace pamc::devices {

namespace {

using nlohmann::json;

constexpr std::array<std::pair<EventKind, std::string_view>, 10> kKinds{{
    {EventKind::Arm, "arm"},
    {EventKind::Disarm, "disarm"},
    {EventKind::Engage, "engage"},
    {EventKind::Release, "release"},
    {EventKind::Halt, "halt"},
    {EventKind::EStop, "estop"},
    {EventKind::Mode, "mode"},
    {EventKind::Calibration, "calibration"},
    {EventKind::Device, "device"},
    {EventKind::Take, "take"},
}};

std::string kindList() {
  std::string list;
  for (const auto& [kind, name] : kKinds) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}

bool digits(std::string_view s, std::size_t from, std::size_t count) {
  if (from + count > s.size()) return false;
  for (std::size_t i = from; i < from + count; ++i)
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

int number(std::string_view s, std::size_t from, std::size_t count) {
  int value = 0;
  for (std::size_t i = from; i < from + count; ++i) value = value * 10 + (s[i] - '0');
  return value;
}

// ISO 8601 in UTC as the log writes it: YYYY-MM-DDTHH:MM:SS, an optional fraction, then Z.
bool isUtcTimestamp(std::string_view s) {
  if (s.size() < 20 || !digits(s, 0, 4) || s[4] != '-' || !digits(s, 5, 2) || s[7] != '-' || !digits(s, 8, 2) ||
      s[10] != 'T' || !digits(s, 11, 2) || s[13] != ':' || !digits(s, 14, 2) || s[16] != ':' || !digits(s, 17, 2))
    return false;
  std::size_t end = 19;
  if (s[end] == '.') {
    std::size_t fraction = 0;
    while (end + 1 + fraction < s.size() && std::isdigit(static_cast<unsigned char>(s[end + 1 + fraction]))) ++fraction;
    if (fraction == 0) return false;
    end += 1 + fraction;
  }
  if (end + 1 != s.size() || s[end] != 'Z') return false;
  const int month = number(s, 5, 2), day = number(s, 8, 2);
  return month >= 1 && month <= 12 && day >= 1 && day <= 31 && number(s, 11, 2) <= 23 && number(s, 14, 2) <= 59 &&
         number(s, 17, 2) <= 60;  // 60: a leap second
}

}  // namespace

std::string utcNowWithMilliseconds() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[40];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", static_cast<int>(ms % 1000));
  return text;
}


std::string_view eventKindName(EventKind kind) {
  for (const auto& [k, name] : kKinds)
    if (k == kind) return name;
  return "device";
}

std::optional<EventKind> eventKindFromName(std::string_view name) {
  for (const auto& [kind, n] : kKinds)
    if (n == name) return kind;
  return std::nullopt;
}

EventLog::EventLog(const std::filesystem::path& path) : path_(path), opened_(std::chrono::steady_clock::now()) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot create the event log's folder: " + ec.message());
  out_.open(path, std::ios::binary | std::ios::app);
  if (!out_) throw std::runtime_error(path.string() + ": cannot open the event log for writing");
}

void EventLog::record(EventKind kind, std::string_view detail) {
  Event event;
  event.time = utcNowWithMilliseconds();
  event.kind = kind;
  event.detail = std::string(detail);
  std::lock_guard lock(mutex_);
  // Taken under the lock, so that t never runs backwards from one line to the next.
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  event.t_s = std::round(t * 1e6) / 1e6;
  // A detail that is not UTF-8 is written with replacement characters rather than lost.
  const std::string line = json{{"time", event.time}, {"t", event.t_s}, {"kind", eventKindName(kind)}, {"detail", event.detail}}
                               .dump(-1, ' ', false, json::error_handler_t::replace) +
                           '\n';
  events_.push_back(std::move(event));
  if (!out_.is_open()) return;
  // One write of the whole line, then flushed: a crash loses nothing already recorded, and a
  // line never mixes with another writer's (the file is opened for appending).
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));
  out_.flush();
  if (!out_) {
    last_error_ = path_.string() + ": writing the event log failed; later events are kept in memory only";
    out_.close();
  }
}

std::vector<Event> EventLog::events() const {
  std::lock_guard lock(mutex_);
  return events_;
}

std::string EventLog::lastError() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

std::vector<Event> readEventLog(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path.string() + ": cannot open the event log");
  std::vector<Event> events;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const bool cut_short = in.eof();  // the last line with no newline after it: a crash cut it
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string at = path.string() + ":" + std::to_string(number) + ": ";
    const auto bad = [&](const std::string& key, const std::string& what) {
      throw core::InputError(at + key + ": " + what);
    };
    const json value = json::parse(line, nullptr, false);
    if (value.is_discarded()) {
      if (cut_short) break;
      throw core::InputError(at + "not a JSON line");
    }
    if (!value.is_object()) throw core::InputError(at + "expected a JSON object {\"time\", \"t\", \"kind\", \"detail\"}");
    for (const auto& [key, member] : value.items())
      if (key != "time" && key != "t" && key != "kind" && key != "detail")
        bad(key, "unknown key (time, t, kind, detail)");
    const auto field = [&](const char* key) -> const json& {
      const auto it = value.find(key);
      if (it == value.end()) bad(key, "missing key");
      return *it;
    };
    Event event;
    const json& time = field("time");
    if (!time.is_string() || !isUtcTimestamp(time.get<std::string>()))
      bad("time", "expected an ISO 8601 UTC time like \"2026-12-15T18:00:00.123Z\", got " + time.dump());
    event.time = time.get<std::string>();
    const json& t = field("t");
    if (!t.is_number() || !std::isfinite(t.get<double>()) || t.get<double>() < 0.0)
      bad("t", "expected seconds since the log was opened (a number >= 0), got " + t.dump());
    event.t_s = t.get<double>();
    const json& kind = field("kind");
    const std::optional<EventKind> parsed = kind.is_string() ? eventKindFromName(kind.get<std::string>()) : std::nullopt;
    if (!parsed) bad("kind", "expected one of " + kindList() + ", got " + kind.dump());
    event.kind = *parsed;
    const json& detail = field("detail");
    if (!detail.is_string()) bad("detail", "expected a string, got " + detail.dump());
    event.detail = detail.get<std::string>();
    events.push_back(std::move(event));
  }
  return events;
}

}  // namespace pamc::devices
