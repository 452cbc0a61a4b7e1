#include "byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "bag_fail.h"
#include "rigcal/core/error.h"

namespace rigcal::bag {

void ByteSource::checkRange(std::uint64_t offset, std::uint64_t n, const char* what) const {
  if (offset > size_ || n > size_ - offset)
    bagFailAt(name_, offset, std::string("truncated file: ") + what + " needs " + std::to_string(n) +
                                 " bytes but the file ends at byte " + std::to_string(size_));
}

namespace {

class FileSource final : public ByteSource {
 public:
  explicit FileSource(const std::string& path) {
    name_ = path;
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0)
      throw Error(ErrorKind::kData, path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw Error(ErrorKind::kData, path, "not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  std::string_view read(std::uint64_t offset, std::uint64_t n, std::string& buffer,
                        const char* what) const override {
    checkRange(offset, n, what);
    buffer.resize(static_cast<std::size_t>(n));
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, buffer.data() + done, static_cast<std::size_t>(n) - done,
                                static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0)
        bagFailAt(name_, offset + done, std::string("read failed: ") + (r < 0 ? std::strerror(errno) : "end of file"));
      done += static_cast<std::size_t>(r);
    }
    return buffer;
  }

 private:
  int fd_ = -1;
};

class MemorySource final : public ByteSource {
 public:
  MemorySource(std::string bytes, const std::string& name) : bytes_(std::move(bytes)) {
    name_ = name;
    size_ = bytes_.size();
  }
  std::string_view read(std::uint64_t offset, std::uint64_t n, std::string&, const char* what) const override {
    checkRange(offset, n, what);
    return std::string_view(bytes_).substr(static_cast<std::size_t>(offset), static_cast<std::size_t>(n));
  }

 private:
  std::string bytes_;
};

class FileSpanBody final : public MessageBody {
 public:
  FileSpanBody(const ByteSource& src, std::uint64_t offset, std::uint64_t n, const char* what)
      : src_(src), offset_(offset), size_(n), what_(what) {}
  std::uint64_t size() const override { return size_; }
  std::string_view read(std::uint64_t offset, std::uint64_t n, std::string& buffer) const override {
    if (offset > size_ || n > size_ - offset)
      bagFailAt(src_.name(), offset_ + offset, std::string("read past the end of ") + what_);
    return src_.read(offset_ + offset, n, buffer, what_);
  }

 private:
  const ByteSource& src_;
  std::uint64_t offset_, size_;
  const char* what_;
};

}  // namespace

std::shared_ptr<const MessageBody> fileSpanBody(const ByteSource& source, std::uint64_t offset, std::uint64_t n,
                                                std::uint64_t slice_bytes, const char* what) {
  auto b = std::make_shared<FileSpanBody>(source, offset, n, what);
  b->slice_bytes = slice_bytes;
  return b;
}

bool SourceWindow::view(std::uint64_t offset, std::uint64_t n, std::string_view* out) {
  if (offset < at_ || offset > end_ || n > end_ - offset) return false;
  if (offset + n > at_ + have_.size()) {
    const std::uint64_t want = std::min(end_ - offset, std::max(n, window_));
    have_ = src_.read(offset, want, buf_, "chunk records");  // into buf_, or a view of an in-memory source
    at_ = offset;
  }
  *out = have_.substr(static_cast<std::size_t>(offset - at_), static_cast<std::size_t>(n));
  return true;
}

std::unique_ptr<ByteSource> openFileSource(const std::string& path) { return std::make_unique<FileSource>(path); }
std::unique_ptr<ByteSource> memorySource(std::string bytes, const std::string& name) {
  return std::make_unique<MemorySource>(std::move(bytes), name);
}

}  // namespace rigcal::bag
