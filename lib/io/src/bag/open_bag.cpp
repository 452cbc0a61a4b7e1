// openBag(): the format by magic (MCAP, ROS 1, SQLite) or, for a directory, a rosbag2 folder.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "bag_fail.h"
#include "rigcal/core/error.h"
#include "mcap_records.h"
#include "readers.h"

namespace rigcal::bag {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kRos1Magic = "#ROSBAG V2.0\n";
constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};

std::string listTopics(const std::vector<TopicInfo>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  return s.empty() ? "none" : s;
}

std::unique_ptr<BagReader> bySource(std::unique_ptr<ByteSource> src, const ReadLimits& limits) {
  std::string buf;
  const std::string_view head = src->read(0, std::min<std::uint64_t>(src->size(), 16), buf, "magic");
  if (head.substr(0, mcap::kMagic.size()) == mcap::kMagic) return openMcap(std::move(src), limits);
  if (head.substr(0, kRos1Magic.size()) == kRos1Magic) return openRos1(std::move(src), limits);
  if (head.substr(0, 13) == "#ROSBAG V1.2\n")
    bagFailAt(src->name(), 0, "ROS 1 bag format version 1.2 is not supported (only 2.0; `rosbag reindex` / `rosbag fix` upgrade it)");
  std::string hex;
  for (unsigned char c : head.substr(0, 8)) {
    const char d[] = "0123456789ABCDEF";
    hex += d[c >> 4];
    hex += d[c & 15];
    hex += ' ';
  }
  bagFailAt(src->name(), 0, "wrong magic: not an MCAP, ROS 1 bag v2.0 or rosbag2 SQLite file (first bytes " + hex + ")");
}

}  // namespace

std::size_t BagReader::topicIndex(const std::string& name) const {
  const auto& t = topics();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].name == name) return i;
  throw Error(ErrorKind::kData, path(), "missing topic '" + name + "'; the bag has: " + listTopics(t));
}

MessageEncoding BagReader::encodingOf(std::size_t topic) const {
  const TopicInfo& t = topics().at(topic);
  if (t.encoding == "cdr") return MessageEncoding::kCdr;
  if (t.encoding == "ros1") return MessageEncoding::kRos1;
  throw Error(ErrorKind::kData, path(), "unknown message encoding '" + t.encoding + "' on topic '" + t.name +
                                            "' (rigcal decodes cdr and ros1)");
}

std::unique_ptr<BagReader> openBag(const std::string& path, const ReadLimits& limits) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return openRosbag2Folder(path, limits);
  if (!fs::exists(path, ec)) throw Error(ErrorKind::kData, path, "no such bag file or rosbag2 folder");
  auto src = openFileSource(path);
  std::string buf;
  if (src->read(0, std::min<std::uint64_t>(src->size(), 16), buf, "magic") == kSqliteMagic) {
    src.reset();
    return openRosbag2Sqlite(path, limits);
  }
  return bySource(std::move(src), limits);
}

std::unique_ptr<BagReader> openBagBytes(std::string bytes, const std::string& name, const ReadLimits& limits) {
  return bySource(memorySource(std::move(bytes), name), limits);
}

std::unique_ptr<BagReader> openRosbag2Folder(const std::string& dir, const ReadLimits& limits) {
  const fs::path meta = fs::path(dir) / "metadata.yaml";
  std::vector<std::string> files;
  if (fs::exists(meta)) {
    YAML::Node info;
    try {
      info = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      throw Error(ErrorKind::kData, meta.string(), std::string("not valid YAML: ") + e.what());
    }
    if (!info || !info["relative_file_paths"] || !info["relative_file_paths"].IsSequence())
      throw Error(ErrorKind::kData, meta.string(), "no rosbag2_bagfile_information.relative_file_paths");
    const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>("") : "";
    const std::string format = info["compression_format"] ? info["compression_format"].as<std::string>("") : "";
    if (!mode.empty() && mode != "NONE" && mode != "none")
      throw Error(ErrorKind::kData, meta.string(), "unsupported compression: rosbag2 " + mode + " compression (" + format +
                                                       "); decompress it with `ros2 bag decompress` first");
    for (const auto& f : info["relative_file_paths"]) files.push_back((fs::path(dir) / f.as<std::string>()).string());
  } else {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".db3" || e.path().extension() == ".mcap") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
  }
  if (files.empty()) throw Error(ErrorKind::kData, dir, "a rosbag2 folder without .db3 or .mcap files");
  std::vector<std::unique_ptr<BagReader>> readers;
  for (const auto& f : files) readers.push_back(openBag(f, limits));
  if (readers.size() == 1) return std::move(readers.front());
  return mergeReaders(std::move(readers), dir);
}

std::unique_ptr<BagReader> openBags(const std::vector<std::string>& paths, const ReadLimits& limits) {
  if (paths.empty()) throw Error(ErrorKind::kData, "no bag files given");
  std::vector<std::unique_ptr<BagReader>> readers;
  for (const auto& p : paths) readers.push_back(openBag(p, limits));
  if (readers.size() == 1) return std::move(readers.front());
  std::string name;
  for (const auto& p : paths) name += (name.empty() ? "" : " + ") + p;
  return mergeReaders(std::move(readers), name);
}

}  // namespace rigcal::bag
