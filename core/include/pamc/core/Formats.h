#pragma once
// Readers and writers of the contract's JSON files, pamc-samples/1 and pamc-result/1
// (frames-and-formats.md). Readers throw InputError with a message of the form
//   "<file>: samples[3].body_in_world[1][2]: expected a finite number, got \"abc\""
// Writers are atomic: a temporary file in the same folder, flushed, then renamed over the target.

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Samples.h"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <string>

namespace pamc::core {

inline constexpr const char* kSamplesFormat = "pamc-samples/1";
inline constexpr const char* kResultFormat = "pamc-result/1";

// A pose from a row-major 4x4 array. `where` prefixes every error ("file: samples[3].key").
// Rotation blocks within kRotationTolerance are replaced by the nearest rotation.
Pose poseFromJson(const nlohmann::json& value, const std::string& where);
nlohmann::json poseToJson(const Pose& X);

SampleSet samplesFromJson(const nlohmann::json& doc, const std::string& source);
nlohmann::json samplesToJson(const SampleSet& set);
SampleSet readSamples(const std::filesystem::path& path);
void writeSamples(const std::filesystem::path& path, const SampleSet& set);

CalibrationResult resultFromJson(const nlohmann::json& doc, const std::string& source);
nlohmann::json resultToJson(const CalibrationResult& result);
CalibrationResult readResult(const std::filesystem::path& path);
void writeResult(const std::filesystem::path& path, const CalibrationResult& result);

// Parses a whole JSON file; InputError naming the file (and byte offset) when it cannot.
nlohmann::json readJsonFile(const std::filesystem::path& path);
// Writes text to path atomically; std::runtime_error naming the path on failure.
void writeFileAtomically(const std::filesystem::path& path, const std::string& content);

}  // namespace pamc::core
