// pamc-samples/1 documents: any JSON text either reads as a sample set or is refused with an
// InputError (the CLI's exit code 2). Any other exception or a crash is a finding.
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
  if (doc.is_discarded()) return 0;
  try {
    const pamc::core::SampleSet set = pamc::core::samplesFromJson(doc, "fuzz.json");
    (void)pamc::core::samplesToJson(set).dump();
  } catch (const pamc::core::InputError&) {
  }
  return 0;
}
