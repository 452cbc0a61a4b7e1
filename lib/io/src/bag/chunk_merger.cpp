#include "chunk_merger.h"

#include <algorithm>

namespace rigcal::bag {

bool takeMessageBytes(const ByteSource& source, SourceWindow& window, std::uint64_t at, std::uint64_t n,
                      std::uint64_t slice, const char* what, PendingMessage& p) {
  if (n > slice) {
    p.body = fileSpanBody(source, at, n, slice, what);
    return true;
  }
  std::string_view v;
  if (!window.view(at, n, &v)) return false;
  auto copy = std::make_shared<std::string>(v);
  p.data = *copy;
  p.buffer = std::move(copy);
  return true;
}

void ChunkMerger::reset(std::vector<BlockRef> blocks, Loader loader) {
  std::stable_sort(blocks.begin(), blocks.end(),
                   [](const BlockRef& a, const BlockRef& b) { return a.start_time_ns < b.start_time_ns; });
  blocks_ = std::move(blocks);
  loader_ = std::move(loader);
  next_block_ = 0;
  heap_ = {};
  current_ = {};
  seq_ = 0;
  pending_per_block_.assign(blocks_.size(), 0);
  resident_ = peak_resident_ = 0;
}

bool ChunkMerger::next(BagMessage& out) {
  if ((current_.buffer || current_.body) && --pending_per_block_[current_.block] == 0) --resident_;
  current_ = {};
  while (next_block_ < blocks_.size() &&
         (heap_.empty() || blocks_[next_block_].start_time_ns <= heap_.top().log_time_ns)) {
    scratch_.clear();
    loader_(blocks_[next_block_].id, scratch_);
    if (!scratch_.empty()) {
      pending_per_block_[next_block_] = scratch_.size();
      peak_resident_ = std::max(peak_resident_, ++resident_);
    }
    for (auto& m : scratch_) {
      m.seq = seq_++;
      m.block = next_block_;
      heap_.push(std::move(m));
    }
    ++next_block_;
    scratch_.clear();
  }
  if (heap_.empty()) return false;
  current_ = heap_.top();
  heap_.pop();
  out.topic = current_.topic;
  out.log_time_ns = current_.log_time_ns;
  out.data = current_.data;
  out.origin = current_.origin;
  out.body = current_.body;
  return true;
}

}  // namespace rigcal::bag
