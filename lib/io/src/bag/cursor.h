// Internal: a bounds-checked reader over one buffer of a bag (a record, a chunk, a message).
// Little-endian and packed by default (MCAP records, ROS 1 records and messages); CDR messages
// switch on alignment (each primitive aligned to its size, measured from the byte after the
// 4-byte encapsulation header: OMG CDR, CORBA 3.3 part 2 section 9.3.1) and may be big-endian.
// Every read past the end throws the bag's named error with the byte offset of the field.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "bag_fail.h"

namespace rigcal::bag {

class Cursor {
 public:
  Cursor(std::string_view data, ByteOrigin origin) : data_(data), origin_(origin) {}

  std::size_t pos() const { return pos_; }
  std::size_t size() const { return data_.size(); }
  std::size_t remaining() const { return data_.size() - pos_; }
  bool atEnd() const { return pos_ == data_.size(); }
  const ByteOrigin& origin() const { return origin_; }
  std::string_view data() const { return data_; }

  void setBigEndian(bool big) { big_endian_ = big; }
  /// CDR alignment on: primitives of size n start at a multiple of n after byte `origin_pos`.
  void setCdrAlignment(std::size_t origin_pos) { align_ = true; align_origin_ = origin_pos; }

  template <class T>
  T get(const char* what) {
    static_assert(std::is_arithmetic_v<T>, "primitive");
    align(sizeof(T), what);
    need(sizeof(T), what);
    unsigned char b[sizeof(T)];
    std::memcpy(b, data_.data() + pos_, sizeof(T));
    if (big_endian_)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::uint8_t u8(const char* what) { return get<std::uint8_t>(what); }
  std::uint16_t u16(const char* what) { return get<std::uint16_t>(what); }
  std::uint32_t u32(const char* what) { return get<std::uint32_t>(what); }
  std::uint64_t u64(const char* what) { return get<std::uint64_t>(what); }

  std::string_view bytes(std::uint64_t n, const char* what) {
    need(n, what);
    std::string_view v = data_.substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  void skip(std::uint64_t n, const char* what) { bytes(n, what); }
  /// A cursor over the next n bytes (errors report their place in this buffer's file).
  Cursor sub(std::uint64_t n, const char* what) {
    ByteOrigin o = origin_;
    o.offset += pos_;
    return Cursor(bytes(n, what), o);
  }
  /// A u32 length followed by that many bytes (MCAP string/bytes, ROS 1 string and uint8[]).
  std::string_view prefixed32(const char* what) { return bytes(u32(what), what); }
  /// A CDR string: u32 length including the terminating NUL, the bytes, the NUL.
  std::string cdrString(const char* what) {
    const std::uint32_t n = u32(what);
    if (n == 0) return {};
    std::string_view s = bytes(n, what);
    return std::string(s.substr(0, s.size() - 1));
  }

  [[noreturn]] void fail(const std::string& what) const { bagFail(origin_, pos_, what); }
  [[noreturn]] void failAt(std::size_t pos, const std::string& what) const { bagFail(origin_, pos, what); }

 private:
  void align(std::size_t n, const char* what) {
    if (!align_ || n <= 1) return;
    const std::size_t rel = pos_ - align_origin_;
    const std::size_t pad = (n - rel % n) % n;
    need(pad, what);
    pos_ += pad;
  }
  void need(std::uint64_t n, const char* what) const {
    if (n > remaining())
      fail(std::string("truncated ") + what + ": needs " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left of " + std::to_string(data_.size()));
  }

  std::string_view data_;
  ByteOrigin origin_;
  std::size_t pos_ = 0;
  bool big_endian_ = false;
  bool align_ = false;
  std::size_t align_origin_ = 0;
};

}  // namespace rigcal::bag
