// Internal: the one way the bag readers fail - a rigcal::Error (kData) naming the file and byte.
#pragma once

#include <cstdint>
#include <string>

#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

/// Throws Error(kData, file, "<where>: <what>") for byte `plus` of the buffer that starts at `origin`.
[[noreturn]] void bagFail(const ByteOrigin& origin, std::uint64_t plus, const std::string& what);
/// Same for a plain file offset.
[[noreturn]] void bagFailAt(const std::string& file, std::uint64_t offset, const std::string& what);

}  // namespace rigcal::bag
