#include "rigcal/io/bag/bag_scans.h"

#include "rigcal/core/error.h"

namespace rigcal::bag {

struct BagScanStream::Impl {
  std::unique_ptr<BagReader> reader;
  std::vector<LidarTopic> lidars;
  std::vector<std::size_t> topic_of;         ///< lidar -> topic index in the reader
  std::vector<std::size_t> lidar_of_topic;   ///< topic index -> lidar (npos: not read)
  std::vector<ScanMessageType> types;
  std::vector<MessageEncoding> encodings;
};

BagScanStream::BagScanStream(const std::vector<std::string>& bag_paths, const std::vector<LidarTopic>& lidars,
                             const ReadLimits& limits)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  ReadLimits sliced = limits;
  if (sliced.message_slice_bytes == 0) sliced.message_slice_bytes = kScanSliceBytes;
  m.reader = openBags(bag_paths, sliced);
  m.lidars = lidars;
  m.lidar_of_topic.assign(m.reader->topics().size(), static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < lidars.size(); ++i) {
    const std::size_t t = m.reader->topicIndex(lidars[i].topic);
    const TopicInfo& info = m.reader->topics()[t];
    if (m.lidar_of_topic[t] != static_cast<std::size_t>(-1))
      throw Error(ErrorKind::kData, m.reader->path(), "topic '" + info.name + "' is given for two lidars");
    m.types.push_back(scanMessageType(info, m.reader->path()));
    m.encodings.push_back(m.reader->encodingOf(t));
    if (info.message_count == 0)
      throw Error(ErrorKind::kData, m.reader->path(), "empty topic '" + info.name + "': the bag holds no message on it");
    m.topic_of.push_back(t);
    m.lidar_of_topic[t] = i;
  }
  m.reader->select(m.topic_of);
}

BagScanStream::~BagScanStream() = default;
BagScanStream::BagScanStream(BagScanStream&&) noexcept = default;
BagScanStream& BagScanStream::operator=(BagScanStream&&) noexcept = default;

bool BagScanStream::next(std::size_t& lidar, Scan& scan) {
  Impl& m = *impl_;
  BagMessage msg;
  if (!m.reader->next(msg)) return false;
  lidar = m.lidar_of_topic.at(msg.topic);
  scan = decodeScan(msg, m.types[lidar], m.encodings[lidar], m.lidars[lidar].decode);
  return true;
}

void BagScanStream::select(const std::vector<std::size_t>& lidars) {
  Impl& m = *impl_;
  std::vector<std::size_t> topics;
  for (const std::size_t k : lidars) topics.push_back(m.topic_of.at(k));
  m.reader->select(topics);
}

const TopicInfo& BagScanStream::topic(std::size_t lidar) const {
  return impl_->reader->topics().at(impl_->topic_of.at(lidar));
}
std::size_t BagScanStream::lidarCount() const { return impl_->lidars.size(); }

std::vector<std::vector<Scan>> readBagScans(const std::vector<std::string>& bag_paths,
                                            const std::vector<LidarTopic>& lidars, const ReadLimits& limits) {
  BagScanStream stream(bag_paths, lidars, limits);
  std::vector<std::vector<Scan>> out(lidars.size());
  std::size_t lidar = 0;
  Scan scan;
  while (stream.next(lidar, scan)) out[lidar].push_back(std::move(scan));
  return out;
}

}  // namespace rigcal::bag
