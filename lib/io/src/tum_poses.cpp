#include "rigcal/io/tum_poses.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "rigcal/core/error.h"

namespace rigcal {

bool parseStampSeconds(const std::string& text, std::int64_t* stamp_ns) {
  if (text.empty()) return false;
  if (text.find_first_of("eE") != std::string::npos) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v) || std::abs(v) > 9.2e9) return false;
    *stamp_ns = std::llround(v * 1e9);
    return true;
  }
  std::size_t i = 0;
  const bool negative = text[0] == '-';
  if (text[0] == '-' || text[0] == '+') i = 1;
  const std::size_t dot = text.find('.', i);
  const std::string whole = text.substr(i, dot == std::string::npos ? std::string::npos : dot - i);
  const std::string frac = dot == std::string::npos ? "" : text.substr(dot + 1);
  if (whole.empty() && frac.empty()) return false;
  if (whole.find_first_not_of("0123456789") != std::string::npos ||
      frac.find_first_not_of("0123456789") != std::string::npos || whole.size() > 10)
    return false;
  std::int64_t ns = whole.empty() ? 0 : std::stoll(whole) * 1'000'000'000;
  std::int64_t f = 0;
  for (std::size_t k = 0; k < 9; ++k) f = f * 10 + (k < frac.size() ? frac[k] - '0' : 0);
  if (frac.size() > 9 && frac[9] >= '5') ++f;  // round on the tenth decimal
  ns += f;
  *stamp_ns = negative ? -ns : ns;
  return true;
}

std::string formatStampSeconds(std::int64_t stamp_ns) {
  const bool negative = stamp_ns < 0;
  const std::uint64_t a = negative ? std::uint64_t(-(stamp_ns + 1)) + 1 : std::uint64_t(stamp_ns);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", negative ? "-" : "", static_cast<unsigned long long>(a / 1'000'000'000),
                static_cast<unsigned long long>(a % 1'000'000'000));
  return buf;
}

std::vector<StampedPose> readTumPoses(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kData, path, "cannot open the pose file (TUM: stamp tx ty tz qx qy qz qw)");
  std::vector<StampedPose> poses;
  int line_no = 0;
  int previous_line = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    auto fail = [&](const std::string& detail) { throw Error(ErrorKind::kData, where + ": " + detail); };
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok.size() != 8)
      fail("expected 8 values (stamp tx ty tz qx qy qz qw), found " + std::to_string(tok.size()));
    StampedPose p;
    if (!parseStampSeconds(tok[0], &p.stamp_ns)) fail("stamp expects seconds, found '" + tok[0] + "'");
    double v[7];
    for (int k = 0; k < 7; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(tok[k + 1].c_str(), &end);
      if (*end != '\0' || end == tok[k + 1].c_str() || !std::isfinite(v[k]))
        fail("value " + std::to_string(k + 2) + " expects a finite number, found '" + tok[k + 1] + "'");
    }
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      fail("quaternion qx qy qz qw has norm " + std::to_string(q.norm()) + ", expected 1");
    q.normalize();
    p.T_W_B = makeSE3(q.toRotationMatrix(), Vec3(v[0], v[1], v[2]));
    if (!poses.empty() && p.stamp_ns <= poses.back().stamp_ns)
      fail("stamp " + tok[0] + " is " + (p.stamp_ns == poses.back().stamp_ns ? "a duplicate of" : "before") +
           " the stamp on line " + std::to_string(previous_line) + ": stamps must increase");
    previous_line = line_no;
    poses.push_back(p);
  }
  if (poses.empty()) throw Error(ErrorKind::kData, path, "no poses (expected lines 'stamp tx ty tz qx qy qz qw')");
  return poses;
}

void writeTumPoses(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ofstream out(path);
  if (!out) throw Error(ErrorKind::kData, path, std::string("cannot write the pose file: ") + std::strerror(errno));
  out << "# stamp[s] tx ty tz[m] qx qy qz qw: T_W_B, base lidar in the world frame (TUM)\n";
  char buf[256];
  for (const StampedPose& p : poses) {
    Eigen::Quaterniond q(p.T_W_B.rotation());
    if (q.w() < 0) q.coeffs() *= -1.0;
    const Vec3 t = p.T_W_B.translation();
    std::snprintf(buf, sizeof buf, " %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", t.x(), t.y(), t.z(), q.x(), q.y(), q.z(),
                  q.w());
    out << formatStampSeconds(p.stamp_ns) << buf;
  }
  if (!out) throw Error(ErrorKind::kData, path, "write error");
}

}  // namespace rigcal
