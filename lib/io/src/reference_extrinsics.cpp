#include "rigcal/io/reference_extrinsics.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <vector>

#include "rigcal/core/error.h"

namespace rigcal::io {

namespace {

[[noreturn]] void fail(const std::string& path, const YAML::Node& at, const std::string& key, const std::string& what) {
  const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
  throw Error(ErrorKind::kData, path + ":" + std::to_string(line) + ": " + key + ": " + what);
}

std::vector<double> numbers(const std::string& path, const YAML::Node& v, const std::string& key, std::size_t n) {
  if (!v.IsSequence() || v.size() != n) fail(path, v, key, "expected " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const YAML::Node& e : v) {
    try {
      out.push_back(e.as<double>());
    } catch (const YAML::Exception&) {
      fail(path, e, key, "expected a number, found '" + YAML::Dump(e) + "'");
    }
    if (!std::isfinite(out.back())) fail(path, e, key, "expected a finite number");
  }
  return out;
}

}  // namespace

ReferenceExtrinsics readReferenceExtrinsics(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(ErrorKind::kData, path, "cannot read the reference file");
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kData, path + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  ReferenceExtrinsics out;
  if (!root.IsMap()) fail(path, root, "", "expected a map with `lidars`");
  if (root["base_lidar"]) {
    try {
      out.base_lidar = root["base_lidar"].as<std::string>();
    } catch (const YAML::Exception&) {
      fail(path, root["base_lidar"], "base_lidar", "expected a string");
    }
  }
  const YAML::Node lidars = root["lidars"];
  if (!lidars || !lidars.IsMap() || lidars.size() == 0) fail(path, root, "lidars", "expected a map lidar name: extrinsic");
  for (const auto& kv : lidars) {
    const std::string name = kv.first.as<std::string>();
    const std::string ctx = "lidars." + name;
    const YAML::Node& n = kv.second;
    if (!n.IsMap()) fail(path, n, ctx, "expected a map");
    SE3 T = SE3::Identity();
    if (n["T_base_lidar"]) {
      const YAML::Node m = n["T_base_lidar"];
      if (!m.IsSequence() || m.size() != 4) fail(path, m, ctx + ".T_base_lidar", "expected 4 rows");
      Mat4 M;
      for (int r = 0; r < 4; ++r) {
        const std::vector<double> row = numbers(path, m[r], ctx + ".T_base_lidar", 4);
        for (int c = 0; c < 4; ++c) M(r, c) = row[static_cast<std::size_t>(c)];
      }
      const Mat3 R = M.topLeftCorner<3, 3>();
      if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0 ||
          (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
        fail(path, m, ctx + ".T_base_lidar", "expected a rigid 4x4 transform (orthonormal rotation, last row 0 0 0 1)");
      T = makeSE3(R, M.topRightCorner<3, 1>());
    } else if (n["translation_m"] && n["rpy_deg"]) {
      const std::vector<double> t = numbers(path, n["translation_m"], ctx + ".translation_m", 3);
      const std::vector<double> rpy = numbers(path, n["rpy_deg"], ctx + ".rpy_deg", 3);
      T = makeSE3(rotationFromRpy(Vec3(rpy[0], rpy[1], rpy[2]) * M_PI / 180.0), Vec3(t[0], t[1], t[2]));
    } else {
      fail(path, n, ctx, "expected T_base_lidar, or translation_m and rpy_deg");
    }
    out.T_base_lidar[name] = T;
  }
  return out;
}

}  // namespace rigcal::io
