// rosbag2 SQLite storage (the rosbag2_storage_default_plugins "sqlite3" plugin): a .db3 SQLite 3
// database with tables topics(id, name, type, serialization_format, offered_qos_profiles, ...) and
// messages(id, topic_id, timestamp, data), timestamp in ns since the epoch, data the serialised
// message (CDR for ROS 2). Messages are streamed with one SQL query ordered by (timestamp, id), one
// row at a time. SQLite has no byte offsets a user can act on, so errors name the file and the
// message row id ("row N") instead. With ReadLimits::message_slice_bytes a blob longer than the
// slice is not fetched by the query (only its length): it comes as a body read through SQLite's
// incremental blob I/O (sqlite3_blob_open on messages.data of its row), a slice at a time.
#include <sqlite3.h>

#include <algorithm>
#include <map>

#include "rigcal/core/error.h"
#include "readers.h"

namespace rigcal::bag {

namespace {

class BlobBody final : public MessageBody {
 public:
  BlobBody(sqlite3* db, std::int64_t row, std::uint64_t size, const std::string& path) : size_(size), row_(row), path_(path) {
    if (sqlite3_blob_open(db, "main", "messages", "data", row, 0, &blob_) != SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db);
      sqlite3_blob_close(blob_);
      throw Error(ErrorKind::kData, path_, "cannot read the data of message row " + std::to_string(row) + " (SQLite: " + why + ")");
    }
  }
  ~BlobBody() override { sqlite3_blob_close(blob_); }
  BlobBody(const BlobBody&) = delete;
  BlobBody& operator=(const BlobBody&) = delete;
  std::uint64_t size() const override { return size_; }
  std::string_view read(std::uint64_t offset, std::uint64_t n, std::string& buffer) const override {
    buffer.resize(static_cast<std::size_t>(n));
    if (offset > size_ || n > size_ - offset ||
        sqlite3_blob_read(blob_, buffer.data(), static_cast<int>(n), static_cast<int>(offset)) != SQLITE_OK)
      throw Error(ErrorKind::kData, path_, "cannot read bytes [" + std::to_string(offset) + ", +" + std::to_string(n) +
                                               ") of message row " + std::to_string(row_));
    return buffer;
  }

 private:
  sqlite3_blob* blob_ = nullptr;
  std::uint64_t size_;
  std::int64_t row_;
  std::string path_;
};

class SqliteReader final : public BagReader {
 public:
  SqliteReader(const std::string& path, const ReadLimits& limits) : path_(path), slice_(limits.message_slice_bytes) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close_v2(db_);
      throw Error(ErrorKind::kData, path_, "cannot open the SQLite database (" + why + ")");
    }
    // A small page cache (the default is 2 MiB): messages are read once, in order, and a blob larger
    // than the cache passes through it anyway; the streaming bound counts what the reader holds.
    sqlite3_exec(db_, "PRAGMA cache_size = -256", nullptr, nullptr, nullptr);
    try {
      readTopics();
    } catch (...) {
      sqlite3_close_v2(db_);
      throw;
    }
  }

  void readTopics() {
    sqlite3_stmt* st = prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id");
    while (step(st)) {
      TopicInfo t;
      t.name = text(st, 1);
      t.type = text(st, 2);
      t.encoding = text(st, 3);
      ids_.push_back(sqlite3_column_int64(st, 0));
      topics_.push_back(std::move(t));
    }
    sqlite3_finalize(st);
    st = prepare("SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id");
    while (step(st)) {
      const auto it = std::find(ids_.begin(), ids_.end(), sqlite3_column_int64(st, 0));
      if (it == ids_.end()) {
        const std::int64_t id = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
        fail("messages name topic_id " + std::to_string(id) + ", which the topics table lacks");
      }
      topics_[static_cast<std::size_t>(it - ids_.begin())].message_count = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
    }
    sqlite3_finalize(st);
  }
  ~SqliteReader() override {
    sqlite3_finalize(query_);
    sqlite3_close_v2(db_);
  }
  SqliteReader(const SqliteReader&) = delete;
  SqliteReader& operator=(const SqliteReader&) = delete;

  const std::string& path() const override { return path_; }
  std::string formatName() const override { return "rosbag2-sqlite"; }
  bool indexed() const override { return true; }
  const std::vector<TopicInfo>& topics() const override { return topics_; }

  void select(const std::vector<std::size_t>& topics) override {
    sqlite3_finalize(query_);
    query_ = nullptr;
    if (topics.empty()) return;  // next() returns false
    std::string in;
    for (std::size_t t : topics) in += (in.empty() ? "" : ",") + std::to_string(ids_.at(t));
    // Column 4: the blob is read by slices (its length, 0 otherwise; data is then NULL).
    const std::string big = "typeof(data) = 'blob' AND length(data) > " + std::to_string(slice_);
    const std::string cols = slice_ == 0 ? "data, id, 0" : "CASE WHEN " + big + " THEN NULL ELSE data END, id, CASE WHEN " +
                                                             big + " THEN length(data) ELSE 0 END";
    query_ = prepare("SELECT topic_id, timestamp, " + cols + " FROM messages WHERE topic_id IN (" + in +
                     ") ORDER BY timestamp, id");
  }

  bool next(BagMessage& out) override {
    if (query_ == nullptr || !step(query_)) return false;
    const auto it = std::find(ids_.begin(), ids_.end(), sqlite3_column_int64(query_, 0));
    out.topic = static_cast<std::size_t>(it - ids_.begin());
    out.log_time_ns = sqlite3_column_int64(query_, 1);
    const void* blob = sqlite3_column_blob(query_, 2);
    const int n = sqlite3_column_bytes(query_, 2);
    out.data = std::string_view(static_cast<const char*>(blob), static_cast<std::size_t>(n));
    row_ = sqlite3_column_int64(query_, 3);
    out.origin = ByteOrigin{path_, 0, -1, row_};
    out.body.reset();
    if (const std::int64_t sliced = sqlite3_column_int64(query_, 4); sliced > 0) {
      auto body = std::make_shared<BlobBody>(db_, row_, static_cast<std::uint64_t>(sliced), path_);
      body->slice_bytes = slice_;
      out.body = std::move(body);
    }
    return true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorKind::kData, path_, what + (db_ ? std::string(" (SQLite: ") + sqlite3_errmsg(db_) + ")" : ""));
  }
  sqlite3_stmt* prepare(const std::string& sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      fail("not a rosbag2 SQLite bag (query '" + sql + "' fails)");
    return st;
  }
  bool step(sqlite3_stmt* st) const {
    const int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("reading the database failed after row " + std::to_string(row_));
  }
  std::string text(sqlite3_stmt* st, int col) const {
    const unsigned char* s = sqlite3_column_text(st, col);
    return s ? reinterpret_cast<const char*>(s) : "";
  }

  std::string path_;
  std::uint64_t slice_ = 0;  ///< ReadLimits::message_slice_bytes
  sqlite3* db_ = nullptr;
  sqlite3_stmt* query_ = nullptr;
  std::vector<std::int64_t> ids_;
  std::vector<TopicInfo> topics_;
  std::int64_t row_ = 0;
};

}  // namespace

std::unique_ptr<BagReader> openRosbag2Sqlite(const std::string& path, const ReadLimits& limits) {
  return std::make_unique<SqliteReader>(path, limits);
}

}  // namespace rigcal::bag
