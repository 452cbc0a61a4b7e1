// A ROS recording read without ROS: one streaming interface over MCAP (.mcap), rosbag2 SQLite
// (.db3, or a rosbag2 folder with metadata.yaml) and ROS 1 bag v2.0 (.bag) files.
//
// Contract: openBag() reads only the index (or, for a file without one, scans it once, one chunk
// at a time) and lists the topics; select() chooses topics; next() returns their messages one at a
// time in log-time order (ties in file order). At most the chunks whose time ranges overlap the
// current message are held in memory, never the whole file. Every failure is a rigcal::Error of
// kind kData whose message names the file and the byte offset ("<file>: at byte N: ...").
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace rigcal::bag {

/// How a topic's messages are serialised.
enum class MessageEncoding {
  kCdr,   ///< ROS 2: OMG CDR (XCDR1) with the 4-byte encapsulation header
  kRos1,  ///< ROS 1 serialisation (little-endian, packed, u32 length prefixes)
};

/// One topic of a bag (in MCAP terms a channel; in ROS 1 all connections of one topic).
struct TopicInfo {
  std::string name;                 ///< e.g. "/lidar/top/points"
  std::string type;                 ///< as recorded, e.g. "sensor_msgs/msg/PointCloud2"
  std::string encoding;             ///< as recorded: "cdr", "ros1", or anything else (unsupported)
  std::uint64_t message_count = 0;  ///< messages in the bag on this topic
};

/// Where byte 0 of a buffer lies in a bag file, for error messages.
struct ByteOrigin {
  std::string_view file;     ///< the bag file (points into the reader; valid while it lives)
  std::uint64_t offset = 0;  ///< file offset of byte 0, or (chunk >= 0) its offset in the chunk's records
  std::int64_t chunk = -1;   ///< file offset of the enclosing compressed chunk record, or -1
  std::int64_t row = -1;     ///< rosbag2 SQLite: the message's row id (offset is then within the row)
  /// "at byte N", "in the chunk at byte C, uncompressed byte N" or "in message row R, byte N",
  /// for byte `plus` of the buffer.
  std::string describe(std::uint64_t plus = 0) const;
};

/// A serialised message read on demand, a slice at a time, instead of held whole: its bytes stay
/// in the file (an uncompressed chunk) or the database row until read.
class MessageBody {
 public:
  virtual ~MessageBody() = default;
  /// The message's length [bytes].
  virtual std::uint64_t size() const = 0;
  /// Bytes [offset, offset + n) of the message (offset + n <= size()): a view into `buffer`.
  /// Throws the bag's named error when the file or row cannot be read.
  virtual std::string_view read(std::uint64_t offset, std::uint64_t n, std::string& buffer) const = 0;
  /// How many bytes a reader of this body should ask for at a time (ReadLimits::message_slice_bytes).
  std::uint64_t slice_bytes = 0;
};

/// One message. `data` (and origin.file) stay valid until the next call to next() of its reader.
struct BagMessage {
  std::size_t topic = 0;          ///< index into BagReader::topics()
  std::int64_t log_time_ns = 0;   ///< log (receive) time [ns since the epoch]
  std::string_view data;          ///< the serialised message (empty when `body` is set)
  ByteOrigin origin;              ///< where data[0] (or body's byte 0) lies
  /// Set instead of `data` for a message read by slices (ReadLimits::message_slice_bytes).
  std::shared_ptr<const MessageBody> body;
};

/// Limits on what a reader accepts before allocating (a corrupt length must not allocate 2^64).
struct ReadLimits {
  std::uint64_t max_chunk_bytes = std::uint64_t{1} << 31;  ///< largest (uncompressed) chunk or record [bytes]
  /// 0: every message comes whole in BagMessage::data. > 0: a message longer than this that lies
  /// uncompressed in the file (MCAP and ROS 1 uncompressed chunks) or in a rosbag2 SQLite row comes
  /// as BagMessage::body instead, which the scan decoders read this many bytes at a time [bytes].
  std::uint64_t message_slice_bytes = 0;
};

class BagReader {
 public:
  virtual ~BagReader() = default;
  /// The path given to openBag().
  virtual const std::string& path() const = 0;
  /// "mcap", "rosbag2-sqlite", "ros1" or "merged".
  virtual std::string formatName() const = 0;
  /// True when opened from the file's index (MCAP summary, ROS 1 index section, SQLite); false
  /// when the file had none and was scanned once at open.
  virtual bool indexed() const = 0;
  /// Every topic of the bag, in a stable order.
  virtual const std::vector<TopicInfo>& topics() const = 0;
  /// Restricts next() to these topics (indices into topics()) and rewinds to the first message.
  virtual void select(const std::vector<std::size_t>& topics) = 0;
  /// The next message of the selected topics in log-time order; false at the end.
  virtual bool next(BagMessage& out) = 0;
  /// The most chunks held in memory at once since select() (0: not a chunked format). One for a
  /// bag written in log-time order; more only where chunks' time ranges overlap.
  virtual std::size_t peakChunksInMemory() const { return 0; }

  /// Index of the topic named `name`; throws a kData Error naming the file and listing the topics.
  std::size_t topicIndex(const std::string& name) const;
  /// The encoding of topic i; throws a kData Error for an encoding other than cdr / ros1.
  MessageEncoding encodingOf(std::size_t topic) const;
};

/// Opens a bag by extension or magic: a .mcap, .db3 or .bag file, or a rosbag2 folder.
std::unique_ptr<BagReader> openBag(const std::string& path, const ReadLimits& limits = {});
/// Opens an MCAP or ROS 1 bag held in memory (`name` is what errors call it); for tests and fuzzing.
std::unique_ptr<BagReader> openBagBytes(std::string bytes, const std::string& name,
                                        const ReadLimits& limits = {});
/// One reader over several bags of one recording: topics merged by name (types must agree),
/// messages merged in log-time order.
std::unique_ptr<BagReader> openBags(const std::vector<std::string>& paths, const ReadLimits& limits = {});

}  // namespace rigcal::bag
