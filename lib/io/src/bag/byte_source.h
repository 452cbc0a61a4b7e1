// Internal: random access to the bytes of one bag file (pread) or of an in-memory copy.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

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

std::unique_ptr<ByteSource> openFileSource(const std::string& path);
std::unique_ptr<ByteSource> memorySource(std::string bytes, const std::string& name);

}  // namespace rigcal::bag
