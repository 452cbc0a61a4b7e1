// Internal: random access to the bytes of one bag file (pread) or of an in-memory copy.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  const std::string& name() const { return name_; }
  std::uint64_t size() const { return size_; }
  /// Bytes [offset, offset + n): a view into memory or into `buffer`. Throws the bag's
  /// "truncated" error naming `what` when the file ends first.
  virtual std::string_view read(std::uint64_t offset, std::uint64_t n, std::string& buffer,
                                const char* what) const = 0;

 protected:
  void checkRange(std::uint64_t offset, std::uint64_t n, const char* what) const;
  std::string name_;
  std::uint64_t size_ = 0;
};

/// Bytes [offset, offset + n) of `source` as a message body read by slices of `slice_bytes`; the
/// source must outlive it. Reads past the file's end throw the "truncated" error naming `what`.
std::shared_ptr<const MessageBody> fileSpanBody(const ByteSource& source, std::uint64_t offset, std::uint64_t n,
                                                std::uint64_t slice_bytes, const char* what);

/// A window over bytes [begin, end) of `source` for walking the records of an uncompressed chunk
/// without holding it: view() refills the window (at least `window_bytes`) when a span leaves it.
class SourceWindow {
 public:
  SourceWindow(const ByteSource& source, std::uint64_t begin, std::uint64_t end, std::uint64_t window_bytes)
      : src_(source), end_(end), window_(window_bytes), at_(begin) {}
  /// Bytes [offset, offset + n) of the file in *out (valid until the next call); false when the span
  /// leaves [begin, end) or starts before the previous one (the walk only goes forward).
  bool view(std::uint64_t offset, std::uint64_t n, std::string_view* out);

 private:
  const ByteSource& src_;
  std::uint64_t end_, window_, at_;
  std::string buf_;
  std::string_view have_;
};

std::unique_ptr<ByteSource> openFileSource(const std::string& path);
std::unique_ptr<ByteSource> memorySource(std::string bytes, const std::string& name);

}  // namespace rigcal::bag
