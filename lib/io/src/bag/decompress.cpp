#include "decompress.h"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <climits>

#include "bag_fail.h"

namespace rigcal::bag {

namespace {

void zstdDecompress(std::string_view in, std::string& out, const ByteOrigin& where) {
  const std::size_t r = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(r)) bagFail(where, 0, std::string("corrupt zstd chunk: ") + ZSTD_getErrorName(r));
  if (r != out.size())
    bagFail(where, 0, "zstd chunk decompresses to " + std::to_string(r) + " bytes, the record says " +
                          std::to_string(out.size()));
}

void lz4Decompress(std::string_view in, std::string& out, const ByteOrigin& where) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
    bagFail(where, 0, "cannot create an lz4 decompression context");
  std::size_t in_pos = 0, out_pos = 0, hint = 1;
  while (hint != 0 && in_pos < in.size()) {
    std::size_t src = in.size() - in_pos, dst = out.size() - out_pos;
    hint = LZ4F_decompress(ctx, out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(hint)) {
      const std::string msg = LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      bagFail(where, 0, "corrupt lz4 chunk: " + msg);
    }
    in_pos += src;
    out_pos += dst;
    if (src == 0 && dst == 0) break;  // no progress: output full or input exhausted
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0) bagFail(where, 0, "truncated lz4 chunk: the frame does not end");
  if (out_pos != out.size())
    bagFail(where, 0, "lz4 chunk decompresses to " + std::to_string(out_pos) + " bytes, the record says " +
                          std::to_string(out.size()));
}

void bz2Decompress(std::string_view in, std::string& out, const ByteOrigin& where) {
  if (in.size() > UINT_MAX || out.size() > UINT_MAX) bagFail(where, 0, "bz2 chunk larger than 4 GiB");
  unsigned int dst = static_cast<unsigned int>(out.size());
  const int r = BZ2_bzBuffToBuffDecompress(out.data(), &dst, const_cast<char*>(in.data()),
                                           static_cast<unsigned int>(in.size()), 0, 0);
  if (r == BZ_OUTBUFF_FULL) bagFail(where, 0, "bz2 chunk decompresses to more than the " + std::to_string(out.size()) + " bytes the record says");
  if (r != BZ_OK) bagFail(where, 0, "corrupt bz2 chunk (libbz2 error " + std::to_string(r) + ")");
  if (dst != out.size())
    bagFail(where, 0, "bz2 chunk decompresses to " + std::to_string(dst) + " bytes, the record says " +
                          std::to_string(out.size()));
}

}  // namespace

void decompressChunk(std::string_view compression, std::string_view in, std::uint64_t size,
                     std::string& out, const ByteOrigin& where) {
  if (compression.empty() || compression == "none") {
    if (in.size() != size)
      bagFail(where, 0, "uncompressed chunk holds " + std::to_string(in.size()) + " bytes, the record says " +
                            std::to_string(size));
    out.assign(in.data(), in.size());
    return;
  }
  if (compression != "zstd" && compression != "lz4" && compression != "bz2")
    bagFail(where, 0, "unsupported compression '" + std::string(compression) +
                          "' (this build reads zstd, lz4, bz2 and uncompressed chunks)");
  out.resize(static_cast<std::size_t>(size));
  if (size == 0 && in.empty()) return;
  if (compression == "zstd") zstdDecompress(in, out, where);
  else if (compression == "lz4") lz4Decompress(in, out, where);
  else bz2Decompress(in, out, where);
}

std::uint32_t crc32(std::string_view data, std::uint32_t crc) {
  // Slicing-by-8 (Kounavis and Berry, "A Systematic Approach to Building High Performance
  // Software-Based CRC Generators", 2005): table k holds the CRC of a byte followed by k zero bytes.
  using Tables = std::array<std::array<std::uint32_t, 256>, 8>;
  static const Tables t = [] {
    Tables x{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      x[0][i] = c;
    }
    for (std::size_t k = 1; k < 8; ++k)
      for (std::uint32_t i = 0; i < 256; ++i) x[k][i] = (x[k - 1][i] >> 8) ^ x[0][x[k - 1][i] & 0xFFu];
    return x;
  }();
  crc = ~crc;
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  std::size_t n = data.size();
  for (; n >= 8; n -= 8, p += 8) {
    const std::uint32_t lo = crc ^ (std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
                                    std::uint32_t{p[3]} << 24);
    crc = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^ t[3][p[4]] ^
          t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]];
  }
  for (; n > 0; --n, ++p) crc = t[0][(crc ^ *p) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

}  // namespace rigcal::bag
