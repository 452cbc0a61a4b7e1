// Several bags (or the files of one split rosbag2) as one: topics merged by name, messages
// merged in log-time order (ties: the earlier-listed bag first). One message per bag is pending.
#include <map>

#include "rigcal/core/error.h"
#include "readers.h"

namespace rigcal::bag {

namespace {

class MergedReader final : public BagReader {
 public:
  MergedReader(std::vector<std::unique_ptr<BagReader>> readers, std::string name)
      : readers_(std::move(readers)), name_(std::move(name)) {
    for (std::size_t r = 0; r < readers_.size(); ++r) {
      std::vector<std::size_t> map;
      for (const TopicInfo& t : readers_[r]->topics()) {
        std::size_t i = 0;
        while (i < topics_.size() && topics_[i].name != t.name) ++i;
        if (i == topics_.size()) {
          topics_.push_back(t);
        } else {
          if (topics_[i].type != t.type || topics_[i].encoding != t.encoding)
            throw Error(ErrorKind::kData, readers_[r]->path(),
                        "topic '" + t.name + "' is " + t.type + " (" + t.encoding + ") here but " + topics_[i].type +
                            " (" + topics_[i].encoding + ") in an earlier bag of the recording");
          topics_[i].message_count += t.message_count;
        }
        map.push_back(i);
      }
      to_merged_.push_back(std::move(map));
    }
  }
  const std::string& path() const override { return name_; }
  std::string formatName() const override { return "merged"; }
  bool indexed() const override {
    for (const auto& r : readers_)
      if (!r->indexed()) return false;
    return true;
  }
  const std::vector<TopicInfo>& topics() const override { return topics_; }
  std::size_t peakChunksInMemory() const override {
    std::size_t n = 0;
    for (const auto& r : readers_) n += r->peakChunksInMemory();
    return n;
  }

  void select(const std::vector<std::size_t>& topics) override {
    pending_.assign(readers_.size(), BagMessage{});
    has_.assign(readers_.size(), false);
    for (std::size_t r = 0; r < readers_.size(); ++r) {
      std::vector<std::size_t> local;
      for (std::size_t i = 0; i < to_merged_[r].size(); ++i)
        for (std::size_t t : topics)
          if (to_merged_[r][i] == t) local.push_back(i);
      readers_[r]->select(local);
      has_[r] = readers_[r]->next(pending_[r]);
    }
    last_ = readers_.size();
  }

  bool next(BagMessage& out) override {
    if (last_ < readers_.size()) has_[last_] = readers_[last_]->next(pending_[last_]);
    std::size_t best = readers_.size();
    for (std::size_t r = 0; r < readers_.size(); ++r)
      if (has_[r] && (best == readers_.size() || pending_[r].log_time_ns < pending_[best].log_time_ns)) best = r;
    last_ = best;
    if (best == readers_.size()) return false;
    out = pending_[best];
    out.topic = to_merged_[best][out.topic];
    return true;
  }

 private:
  std::vector<std::unique_ptr<BagReader>> readers_;
  std::string name_;
  std::vector<TopicInfo> topics_;
  std::vector<std::vector<std::size_t>> to_merged_;
  std::vector<BagMessage> pending_;
  std::vector<bool> has_;
  std::size_t last_ = 0;
};

}  // namespace

std::unique_ptr<BagReader> mergeReaders(std::vector<std::unique_ptr<BagReader>> readers, const std::string& name) {
  return std::make_unique<MergedReader>(std::move(readers), name);
}

}  // namespace rigcal::bag
