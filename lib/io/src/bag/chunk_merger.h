// Internal: log-time order over chunked bags (MCAP, ROS 1) in bounded memory.
//
// The blocks (chunks) are sorted by their start time. Before the earliest pending message at time t
// is returned, every block starting at or before t is loaded; a block not yet loaded starts after
// t, so none of its messages can come first. Only blocks whose time ranges overlap the current
// message are held: one chunk at a time for a bag written in time order. Ties keep load order and
// the order within a block, so the output is deterministic.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "byte_source.h"
#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

/// A message decoded from a loaded block; `buffer` keeps the block's bytes alive.
struct PendingMessage {
  std::int64_t log_time_ns = 0;
  std::size_t topic = 0;
  std::string_view data;
  ByteOrigin origin;
  std::shared_ptr<const std::string> buffer;
  std::shared_ptr<const MessageBody> body;  ///< set instead of data for a message read by slices
  std::uint64_t seq = 0;  ///< set by the merger
  std::size_t block = 0;  ///< set by the merger: the block it came from
};

/// A block to load, by its earliest message time.
struct BlockRef {
  std::int64_t start_time_ns = 0;
  std::size_t id = 0;  ///< passed back to the loader
};

/// The bytes of a message read from an uncompressed chunk through `window`: bytes [at, at + n) of
/// `source` as a body read by slices of `slice` bytes when longer than that (`what` names them in
/// errors), else a copy out of the window. False when the window cannot give them.
bool takeMessageBytes(const ByteSource& source, SourceWindow& window, std::uint64_t at, std::uint64_t n,
                      std::uint64_t slice, const char* what, PendingMessage& p);

class ChunkMerger {
 public:
  using Loader = std::function<void(std::size_t id, std::vector<PendingMessage>& out)>;

  void reset(std::vector<BlockRef> blocks, Loader loader);
  bool next(BagMessage& out);
  /// The most blocks whose messages were in memory at once since reset() (the streaming bound).
  std::size_t peakResidentBlocks() const { return peak_resident_; }

 private:
  struct Later {
    bool operator()(const PendingMessage& a, const PendingMessage& b) const {
      return a.log_time_ns != b.log_time_ns ? a.log_time_ns > b.log_time_ns : a.seq > b.seq;
    }
  };
  std::vector<BlockRef> blocks_;
  std::size_t next_block_ = 0;
  Loader loader_;
  std::priority_queue<PendingMessage, std::vector<PendingMessage>, Later> heap_;
  std::vector<PendingMessage> scratch_;
  PendingMessage current_;  ///< holds the returned message's buffer until the next call
  std::uint64_t seq_ = 0;
  std::vector<std::size_t> pending_per_block_;  ///< by position in blocks_
  std::size_t resident_ = 0, peak_resident_ = 0;
};

}  // namespace rigcal::bag
