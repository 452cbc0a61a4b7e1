#include "bag_fail.h"

#include "rigcal/core/error.h"

namespace rigcal::bag {

std::string ByteOrigin::describe(std::uint64_t plus) const {
  if (row >= 0) return "in message row " + std::to_string(row) + ", byte " + std::to_string(offset + plus);
  if (chunk < 0) return "at byte " + std::to_string(offset + plus);
  return "in the chunk at byte " + std::to_string(chunk) + ", uncompressed byte " +
         std::to_string(offset + plus);
}

void bagFail(const ByteOrigin& origin, std::uint64_t plus, const std::string& what) {
  throw Error(ErrorKind::kData, std::string(origin.file), origin.describe(plus) + ": " + what);
}

void bagFailAt(const std::string& file, std::uint64_t offset, const std::string& what) {
  throw Error(ErrorKind::kData, file, "at byte " + std::to_string(offset) + ": " + what);
}

}  // namespace rigcal::bag
