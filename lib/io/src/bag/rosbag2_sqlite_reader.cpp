// rosbag2 SQLite storage (the rosbag2_storage_default_plugins "sqlite3" plugin): a .db3 SQLite 3
// database with tables topics(id, name, type, serialization_format, offered_qos_profiles, ...) and
// messages(id, topic_id, timestamp, data), timestamp in ns since the epoch, data the serialised
// message (CDR for ROS 2). Messages are streamed with one SQL query ordered by (timestamp, id), one
// row at a time. SQLite has no byte offsets a user can act on, so errors name the file and the
// message row id ("row N") instead.
#include <sqlite3.h>

#include <algorithm>
#include <map>

#include "rigcal/core/error.h"
#include "readers.h"

namespace rigcal::bag {

namespace {

class SqliteReader final : public BagReader {
 public:
  explicit SqliteReader(const std::string& path) : path_(path) {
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
    query_ = prepare("SELECT topic_id, timestamp, data, id FROM messages WHERE topic_id IN (" + in +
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
  sqlite3* db_ = nullptr;
  sqlite3_stmt* query_ = nullptr;
  std::vector<std::int64_t> ids_;
  std::vector<TopicInfo> topics_;
  std::int64_t row_ = 0;
};

}  // namespace

std::unique_ptr<BagReader> openRosbag2Sqlite(const std::string& path) { return std::make_unique<SqliteReader>(path); }

}  // namespace rigcal::bag
