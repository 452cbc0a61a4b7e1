// libFuzzer target: the MCAP reader on arbitrary bytes named "fuzz.mcap" - magic, Header, Footer,
// the summary section (Statistics, Channel, Schema, ChunkIndex records, summary CRC), the linear
// scan of the data section when the summary is missing or incomplete, chunk decompression (zstd,
// lz4) and CRCs, and every record inside the chunks while all topics are read to the end. ROS 1
// bags (the other magic openBagBytes accepts) are reached too. A rigcal::Error is the expected
// outcome for malformed input; anything else is a finding. docs/reliability.md "Fuzzing".
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <string>

#include "rigcal/core/error.h"
#include "rigcal/io/bag/bag_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rigcal::bag::ReadLimits limits;
  limits.max_chunk_bytes = std::uint64_t{1} << 22;  // 4 MiB: a corrupt size must fail, not allocate
  try {
    auto bag = rigcal::bag::openBagBytes(std::string(reinterpret_cast<const char*>(data), size), "fuzz.mcap", limits);
    std::vector<std::size_t> all(bag->topics().size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    bag->select(all);
    rigcal::bag::BagMessage m;
    std::size_t bytes = 0;
    while (bag->next(m)) bytes += m.data.size();
    (void)bytes;
  } catch (const rigcal::Error&) {
  }
  return 0;
}
