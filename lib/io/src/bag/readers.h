// Internal: the format readers behind openBag().
#pragma once

#include <memory>
#include <string>

#include "byte_source.h"
#include "rigcal/io/bag/bag_reader.h"

namespace rigcal::bag {

std::unique_ptr<BagReader> openMcap(std::unique_ptr<ByteSource> source, const ReadLimits& limits);
std::unique_ptr<BagReader> openRos1(std::unique_ptr<ByteSource> source, const ReadLimits& limits);
std::unique_ptr<BagReader> openRosbag2Sqlite(const std::string& path, const ReadLimits& limits);
/// A rosbag2 folder: its metadata.yaml's files (sqlite3 or mcap), merged.
std::unique_ptr<BagReader> openRosbag2Folder(const std::string& dir, const ReadLimits& limits);
std::unique_ptr<BagReader> mergeReaders(std::vector<std::unique_ptr<BagReader>> readers, const std::string& name);

}  // namespace rigcal::bag
