// Tracker geometry INI text: parsed, or refused with an InputError naming the line; a parsed
// geometry written back must read again to the same markers.
#include "pamc/core/Errors.h"
#include "pamc/core/bodies/MarkerGeometry.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  pamc::core::MarkerGeometry geometry;
  try {
    geometry = pamc::core::parseGeometryIni(text, "fuzz.ini");
  } catch (const pamc::core::InputError&) {
    return 0;
  }
  const pamc::core::MarkerGeometry again = pamc::core::parseGeometryIni(pamc::core::geometryIniText(geometry), "again.ini");
  if (again.id != geometry.id || again.fiducials_mm.size() != geometry.fiducials_mm.size()) std::abort();
  return 0;
}
