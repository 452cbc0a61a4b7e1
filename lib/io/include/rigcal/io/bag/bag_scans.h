// The entry point for the config layer: (bag paths, one topic per lidar) -> each lidar's Scans,
// streamed in log-time order. Proposed config (docs/input-formats.md "ROS bags"):
//   data: [recording_0.mcap, recording_1.mcap]      # or .db3, a rosbag2 folder, .bag
//   lidars: - name: top   topic: /lidar/top/points
// The constructor validates everything a run needs before any scan is read, so a bad bag fails
// before anything is written: each topic exists, has a lidar message type, a cdr or ros1 encoding
// and at least one message. Each failure is a rigcal::Error (kData) naming the file.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rigcal/core/scan.h"
#include "rigcal/io/bag/bag_reader.h"
#include "rigcal/io/bag/scan_decoder.h"

namespace rigcal::bag {

/// What one lidar reads from the bags.
struct LidarTopic {
  std::string topic;          ///< e.g. "/lidar/top/points"
  ScanDecodeOptions decode;   ///< per-point time override (default: the driver conventions)
};

/// The slice a BagScanStream reads messages by when ReadLimits::message_slice_bytes is 0 [bytes].
inline constexpr std::uint64_t kScanSliceBytes = 256 * 1024;

class BagScanStream {
 public:
  BagScanStream(const std::vector<std::string>& bag_paths, const std::vector<LidarTopic>& lidars,
                const ReadLimits& limits = {});
  ~BagScanStream();
  BagScanStream(BagScanStream&&) noexcept;
  BagScanStream& operator=(BagScanStream&&) noexcept;

  /// The next scan of any selected lidar in log-time order; `lidar` indexes the constructor's
  /// list. False at the end. Memory: the current chunk(s) and one decoded scan; a message in an
  /// uncompressed chunk or a SQLite row is decoded a slice at a time, never held whole
  /// (ReadLimits::message_slice_bytes; kScanSliceBytes when the limits give 0).
  bool next(std::size_t& lidar, Scan& scan);
  /// Rewinds to the first message and restricts next() to these lidars (indices into the
  /// constructor's list; the constructor selects all): one more front-to-back pass over the bags,
  /// decoding only these topics' messages.
  void select(const std::vector<std::size_t>& lidars);
  /// The bag's description of lidar i's topic (type, encoding, message count).
  const TopicInfo& topic(std::size_t lidar) const;
  std::size_t lidarCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Every scan of every lidar, in memory (tests, small recordings); result[i] is lidar i's scans.
std::vector<std::vector<Scan>> readBagScans(const std::vector<std::string>& bag_paths,
                                            const std::vector<LidarTopic>& lidars, const ReadLimits& limits = {});

}  // namespace rigcal::bag
