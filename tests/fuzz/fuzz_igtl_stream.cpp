// OpenIGTLink byte streams: the parser must never crash, hang or read out of bounds, whatever
// the bytes and however they are split. The first byte chooses the split point.
#include "pamc/devices/net/IgtlCodec.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  using namespace pamc::devices::igtl;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  const std::size_t cut = bytes.empty() ? 0 : data[0] % (bytes.size() + 1);
  StreamParser parser(4096);
  std::vector<Message> out;
  if (parser.feed(bytes.first(cut), out)) parser.feed(bytes.subspan(cut), out);
  for (const Message& m : out) {
    if (m.kind == Kind::Unknown) std::abort();  // unknown types are skipped, never handed out
    for (const ToolPose& t : m.tools)
      if (!t.X_KTool.matrix().allFinite()) std::abort();
  }
  return 0;
}
