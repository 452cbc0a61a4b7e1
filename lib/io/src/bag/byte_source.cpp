#include "byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

}  // namespace

std::unique_ptr<ByteSource> openFileSource(const std::string& path) { return std::make_unique<FileSource>(path); }
std::unique_ptr<ByteSource> memorySource(std::string bytes, const std::string& name) {
  return std::make_unique<MemorySource>(std::move(bytes), name);
}

}  // namespace rigcal::bag
