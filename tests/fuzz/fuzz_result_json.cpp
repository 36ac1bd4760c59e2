// pamc-result/1 documents: read, or refused with an InputError; nothing else.
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
  if (doc.is_discarded()) return 0;
  try {
    const pamc::core::CalibrationResult result = pamc::core::resultFromJson(doc, "fuzz.json");
    (void)pamc::core::resultToJson(result).dump();
  } catch (const pamc::core::InputError&) {
  }
  return 0;
}
