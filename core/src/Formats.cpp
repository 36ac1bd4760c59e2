#include "pamc/core/Formats.h"

#include "pamc/core/Units.h"
#include "JsonReading.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

namespace pamc::core {
namespace {

using namespace json_reading;

// {"position_mm": x, "rotation_deg": y}: both keys required, finite and not negative, no others.
PoseTolerance toleranceFromJson(const json& value, const std::string& where) {
  if (!value.is_object()) reject(where, "expected an object {\"position_mm\", \"rotation_deg\"}, got " + shown(value));
  rejectUnknownKeys(value, {"position_mm", "rotation_deg"}, where);
  const auto nonNegative = [&](const char* key) {
    const std::string at = child(where, key);
    const double x = finiteNumber(member(value, key, where), at);
    if (x < 0.0) reject(at, "expected a standard deviation >= 0, got " + shown(value[key]));
    return x;
  };
  return {nonNegative("position_mm"), nonNegative("rotation_deg")};
}

}  // namespace

Pose poseFromJson(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 4)
    reject(where, "expected a 4x4 array of rows, got " + shown(value));
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    const std::string row_where = where + "[" + std::to_string(r) + "]";
    const json& row = value[r];
    if (!row.is_array() || row.size() != 4)
      reject(row_where, "expected a row of 4 numbers, got " + shown(row));
    for (int c = 0; c < 4; ++c)
      M(r, c) = finiteNumber(row[c], row_where + "[" + std::to_string(c) + "]");
  }
  if (M(3, 0) != 0.0 || M(3, 1) != 0.0 || M(3, 2) != 0.0 || M(3, 3) != 1.0)
    reject(where + "[3]", "last row must be [0,0,0,1], got " + shown(value[3]));
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (const auto defect = rotationDefect(R)) reject(where, *defect);
  return makePose(nearestRotation(R), M.topRightCorner<3, 1>());
}

json poseToJson(const Pose& X) {
  const Eigen::Matrix4d M = X.matrix();
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(r == 3 ? (c == 3 ? 1.0 : 0.0) : M(r, c));
    rows.push_back(row);
  }
  return rows;
}

SampleSet samplesFromJson(const json& doc, const std::string& source) {
  const std::string top = expectFormat(doc, kSamplesFormat, source);
  if (const auto units = doc.find("units"); units != doc.end()) {
    const std::string u = text(*units, child(top, "units"));
    if (u != "mm") reject(child(top, "units"), "expected \"mm\", got \"" + u + "\"");
  }
  SampleSet set;
  if (const auto mount = doc.find("body_in_flange"); mount != doc.end() && !mount->is_null())
    set.X_FTc = poseFromJson(*mount, child(top, "body_in_flange"));
  if (const auto tolerance = doc.find("body_in_flange_tolerance"); tolerance != doc.end() && !tolerance->is_null())
    set.X_FTc_tolerance = toleranceFromJson(*tolerance, child(top, "body_in_flange_tolerance"));
  const json& samples = member(doc, "samples", top);
  if (!samples.is_array()) reject(child(top, "samples"), "expected an array, got " + shown(samples));
  if (samples.empty()) reject(child(top, "samples"), "no samples");
  set.samples.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::string where = child(top, "samples[" + std::to_string(i) + "]");
    const json& s = samples[i];
    Sample sample;
    sample.X_BF = poseFromJson(member(s, "flange_in_base", where), child(where, "flange_in_base"));
    sample.X_WM = poseFromJson(member(s, "body_in_world", where), child(where, "body_in_world"));
    if (const auto t = s.find("time"); t != s.end() && !t->is_null())
      sample.time_s = finiteNumber(*t, child(where, "time"));
    set.samples.push_back(sample);
  }
  return set;
}

json samplesToJson(const SampleSet& set) {
  json doc = {{"format", kSamplesFormat}, {"units", "mm"}};
  if (set.X_FTc) doc["body_in_flange"] = poseToJson(*set.X_FTc);
  if (set.X_FTc_tolerance)
    doc["body_in_flange_tolerance"] = {{"position_mm", set.X_FTc_tolerance->position_mm},
                                       {"rotation_deg", set.X_FTc_tolerance->rotation_deg}};
  json samples = json::array();
  for (const Sample& s : set.samples) {
    json entry = {{"flange_in_base", poseToJson(s.X_BF)}, {"body_in_world", poseToJson(s.X_WM)}};
    if (s.time_s) entry["time"] = *s.time_s;
    samples.push_back(entry);
  }
  doc["samples"] = samples;
  return doc;
}

CalibrationResult resultFromJson(const json& doc, const std::string& source) {
  const std::string top = expectFormat(doc, kResultFormat, source);
  CalibrationResult r;
  r.method = text(member(doc, "method", top), child(top, "method"));
  r.X_WB = poseFromJson(member(doc, "base_in_world", top), child(top, "base_in_world"));
  if (const auto mount = doc.find("body_in_flange"); mount != doc.end() && !mount->is_null())
    r.X_FM = poseFromJson(*mount, child(top, "body_in_flange"));
  if (const auto n = doc.find("samples_used"); n != doc.end())
    r.samples_used = static_cast<int>(finiteNumber(*n, child(top, "samples_used")));
  if (const auto out = doc.find("outliers"); out != doc.end()) {
    if (!out->is_array()) reject(child(top, "outliers"), "expected an array, got " + shown(*out));
    for (std::size_t i = 0; i < out->size(); ++i)
      r.outliers.push_back(static_cast<int>(
          finiteNumber((*out)[i], child(top, "outliers[" + std::to_string(i) + "]"))));
  }
  if (const auto res = doc.find("residuals"); res != doc.end()) {
    const std::string where = child(top, "residuals");
    r.residual_position_rms_mm = finiteNumber(member(*res, "position_rms_mm", where), child(where, "position_rms_mm"));
    r.residual_rotation_rms_rad =
        finiteNumber(member(*res, "rotation_rms_deg", where), child(where, "rotation_rms_deg")) / kDegPerRad;
  }
  if (const auto unc = doc.find("uncertainty"); unc != doc.end()) {
    const std::string where = child(top, "uncertainty");
    r.uncertainty_position_mm = finiteNumber(member(*unc, "position_mm", where), child(where, "position_mm"));
    r.uncertainty_rotation_rad =
        finiteNumber(member(*unc, "rotation_deg", where), child(where, "rotation_deg")) / kDegPerRad;
  }
  if (const auto warnings = doc.find("warnings"); warnings != doc.end()) {
    if (!warnings->is_array()) reject(child(top, "warnings"), "expected an array, got " + shown(*warnings));
    for (std::size_t i = 0; i < warnings->size(); ++i)
      r.warnings.push_back(text((*warnings)[i], child(top, "warnings[" + std::to_string(i) + "]")));
  }
  if (const auto h = doc.find("holdout"); h != doc.end()) {
    const std::string where = child(top, "holdout");
    r.holdout = HoldoutCheck{
        static_cast<int>(finiteNumber(member(*h, "folds", where), child(where, "folds"))),
        finiteNumber(member(*h, "position_rms_mm", where), child(where, "position_rms_mm")),
        finiteNumber(member(*h, "rotation_rms_deg", where), child(where, "rotation_rms_deg")) / kDegPerRad};
  }
  if (const auto m = doc.find("mount_check"); m != doc.end()) {
    const std::string where = child(top, "mount_check");
    r.mount_check = MountCheck{finiteNumber(member(*m, "dp_mm", where), child(where, "dp_mm")),
                               finiteNumber(member(*m, "dtheta_deg", where), child(where, "dtheta_deg")) / kDegPerRad};
  }
  if (const auto created = doc.find("created"); created != doc.end())
    r.created = text(*created, child(top, "created"));
  if (const auto ms = doc.find("compute_ms"); ms != doc.end())
    r.compute_ms = finiteNumber(*ms, child(top, "compute_ms"));
  if (const auto d = doc.find("duration_s"); d != doc.end())
    r.duration_s = finiteNumber(*d, child(top, "duration_s"));
  if (const auto p = doc.find("postures"); p != doc.end()) {
    const double v = finiteNumber(*p, child(top, "postures"));
    if (v < 1.0 || v != std::floor(v)) reject(child(top, "postures"), "expected a whole number >= 1, got " + shown(*p));
    r.postures = static_cast<int>(v);
  }
  return r;
}

json resultToJson(const CalibrationResult& r) {
  json residuals = json::array();
  for (const SampleResidual& s : r.sample_residuals)
    residuals.push_back({{"position_mm", s.position_mm}, {"rotation_deg", s.rotation_rad * kDegPerRad}});
  json doc = {
      {"format", kResultFormat},
      {"method", r.method},
      {"base_in_world", poseToJson(r.X_WB)},
      {"body_in_flange", poseToJson(r.X_FM)},
      {"samples_used", r.samples_used},
      {"outliers", r.outliers},
      {"residuals",
       {{"position_rms_mm", r.residual_position_rms_mm},
        {"rotation_rms_deg", r.residual_rotation_rms_rad * kDegPerRad}}},
      {"uncertainty",
       {{"position_mm", r.uncertainty_position_mm},
        {"rotation_deg", r.uncertainty_rotation_rad * kDegPerRad}}},
      {"warnings", r.warnings},
      {"created", r.created},
      {"sample_residuals", residuals},
  };
  if (r.holdout)
    doc["holdout"] = {{"folds", r.holdout->folds},
                      {"position_rms_mm", r.holdout->position_rms_mm},
                      {"rotation_rms_deg", r.holdout->rotation_rms_rad * kDegPerRad}};
  if (r.mount_check)
    doc["mount_check"] = {{"dp_mm", r.mount_check->position_mm},
                          {"dtheta_deg", r.mount_check->rotation_rad * kDegPerRad}};
  if (r.compute_ms) doc["compute_ms"] = *r.compute_ms;
  if (r.duration_s) doc["duration_s"] = *r.duration_s;
  if (r.postures) doc["postures"] = *r.postures;
  return doc;
}

json readJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
  std::ostringstream content;
  content << in.rdbuf();
  try {
    return json::parse(content.str());
  } catch (const json::parse_error& e) {
    throw InputError(path.string() + ": not valid JSON at byte " + std::to_string(e.byte) + ": " +
                     e.what());
  }
}

SampleSet readSamples(const std::filesystem::path& path) {
  return samplesFromJson(readJsonFile(path), path.string());
}

CalibrationResult readResult(const std::filesystem::path& path) {
  return resultFromJson(readJsonFile(path), path.string());
}

void writeSamples(const std::filesystem::path& path, const SampleSet& set) {
  writeFileAtomically(path, samplesToJson(set).dump(1) + "\n");
}

void writeResult(const std::filesystem::path& path, const CalibrationResult& result) {
  writeFileAtomically(path, resultToJson(result).dump(1) + "\n");
}

void writeFileAtomically(const std::filesystem::path& path, const std::string& content) {
  const auto fail = [&](const std::string& step) {
    throw std::runtime_error(path.string() + ": cannot write (" + step + "): " + std::strerror(errno));
  };
  std::random_device entropy;
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(entropy());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail("create " + tmp.string());
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int saved = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      errno = saved;
      fail("write");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    fail("flush");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    fail("rename");
  }
}

}  // namespace pamc::core
