// report.txt / report.html (io/report.h) and the merged-map PCD (io/merged_cloud.h): the files
// exist, the HTML is self-contained (no scripts, no external references) with every image a valid
// embedded PNG, both reports show the numbers of the result, the summary comes first, the zoom
// finds the misaligned shared planes, and the inverse's covariance is the first-order one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

#include "rigcal/core/error.h"
#include "rigcal/io/point_file.h"
#include "rigcal/io/outputs.h"
#include "rigcal/io/report.h"
#include "report_internal.h"
#include "test_results_io_fixture.h"

namespace fs = std::filesystem;
using namespace rigcal;

namespace {

// printf's %.Nf, except that a value printing as zero has no minus sign.
std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::vector<std::uint8_t> base64Decode(const std::string& s) {
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    int v;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else break;  // '='
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

struct PngInfo {
  bool valid = false;
  std::uint32_t width = 0, height = 0;
};

// PNG signature and the IHDR chunk's size.
PngInfo pngInfo(const std::vector<std::uint8_t>& b) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  PngInfo info;
  if (b.size() < 33 || std::memcmp(b.data(), kSignature, 8) != 0 || std::memcmp(b.data() + 12, "IHDR", 4) != 0) {
    return info;
  }
  const auto be32 = [&b](std::size_t at) {
    return (std::uint32_t(b[at]) << 24) | (std::uint32_t(b[at + 1]) << 16) | (std::uint32_t(b[at + 2]) << 8) | b[at + 3];
  };
  info.width = be32(16);
  info.height = be32(20);
  info.valid = std::memcmp(b.data() + b.size() - 8, "IEND", 4) == 0;
  return info;
}

struct Written {
  CalibrationResult result;
  MergedClouds before, after;
  fs::path dir;
  std::string text, html;
};

Written writeSynthetic(const std::string& name) {
  Written w;
  w.result = test::syntheticResult();
  test::syntheticClouds(&w.before, &w.after);
  w.dir = test::freshDir(name);
  const std::vector<std::string> files = io::writeReport(w.result, w.before, w.after, w.dir.string());
  EXPECT_EQ(files.size(), 2u);
  w.text = test::readFile(w.dir / "report.txt");
  w.html = test::readFile(w.dir / "report.html");
  return w;
}

}  // namespace

TEST(Report, HtmlIsSelfContainedWithEveryImageAValidPng) {
  const Written w = writeSynthetic("report_images");
  EXPECT_EQ(w.html.find("<script"), std::string::npos);
  EXPECT_EQ(w.html.find("http://"), std::string::npos);
  EXPECT_EQ(w.html.find("https://"), std::string::npos);
  int images = 0;
  // (std::regex recurses per character: a 100 kB data URI overflows the stack, so search by hand.)
  for (std::size_t at = w.html.find("src=\""); at != std::string::npos; at = w.html.find("src=\"", at + 1)) {
    const std::size_t end = w.html.find('"', at + 5);
    ASSERT_NE(end, std::string::npos);
    const std::string uri = w.html.substr(at + 5, end - at - 5);
    ASSERT_EQ(uri.rfind("data:image/png;base64,", 0), 0u) << uri.substr(0, 60);
    const PngInfo info = pngInfo(base64Decode(uri.substr(22)));
    EXPECT_TRUE(info.valid);
    EXPECT_GT(info.width, 100u);
    EXPECT_GT(info.height, 100u);
    ++images;
  }
  // Map top + side, before + after; at least one plane zoom; histogram; cost.
  EXPECT_GE(images, 4 + 1 + 2);
  for (const char* id : {"map_top_before", "map_top_after", "map_side_before", "map_side_after", "plane_1",
                         "thickness_histogram", "cost"}) {
    EXPECT_NE(w.html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
}

TEST(Report, BothReportsShowTheNumbersSummaryFirst) {
  const Written w = writeSynthetic("report_numbers");
  const CalibrationResult& r = w.result;
  for (const std::string* doc : {&w.text, &w.html}) {
    const std::string& d = *doc;
    for (const LidarResult& l : r.lidars) {
      EXPECT_NE(d.find(l.name), std::string::npos) << l.name;
      // The mm residuals of the summary.
      const std::string before_mm = fixed(l.residual_rms_m_before * 1000, 2), after_mm = fixed(l.residual_rms_m * 1000, 2);
      EXPECT_TRUE(d.find(before_mm + " -&gt; " + after_mm) != std::string::npos ||
                  d.find(before_mm + " -> " + after_mm) != std::string::npos)
          << l.name;
      if (l.name == r.base_lidar) continue;  // the base has no extrinsic to show
      // "x = <t> +- <sigma>" of the per-lidar section, for the extrinsic and its inverse.
      const Vec3 t = l.T_base_lidar.translation();
      const Vec3 sigma_t = l.covariance.diagonal().tail<3>().cwiseSqrt();
      EXPECT_NE(d.find("x = " + fixed(t.x(), 6) + " +- " + fixed(sigma_t.x(), 6)), std::string::npos) << l.name;
      const Vec3 rpy = rpyFromRotation(l.T_base_lidar.rotation()) * 180.0 / M_PI;
      EXPECT_NE(d.find("yaw = " + fixed(rpy.z(), 4)), std::string::npos) << l.name;
      const SE3 inv = l.T_base_lidar.inverse();
      EXPECT_NE(d.find("z = " + fixed(inv.translation().z(), 6)), std::string::npos) << l.name;
      const double change_deg = rotationDistance(l.T_base_lidar_initial, l.T_base_lidar) * 180.0 / M_PI;
      EXPECT_NE(d.find("hange from the initial guess"), std::string::npos);
      EXPECT_NE(d.find(fixed(change_deg, 4) + " deg"), std::string::npos) << l.name;
    }
    EXPECT_NE(d.find(fixed(r.map_thickness_m_before * 1000, 2) + " mm"), std::string::npos);
    EXPECT_NE(d.find(fixed(r.map_thickness_m_after * 1000, 2) + " mm"), std::string::npos);
    EXPECT_NE(d.find("translation along z of lidar yes is constrained to +-5 mm"), std::string::npos);
    EXPECT_NE(d.find("EXCEEDS the configured limits"), std::string::npos);  // lidar 2 is not ok
    EXPECT_NE(d.find("round 1 / joint"), std::string::npos);
    EXPECT_NE(d.find("association"), std::string::npos);
    EXPECT_NE(d.find("sweep dir/with: colon"), std::string::npos);
    // Co-visibility entries.
    EXPECT_NE(d.find("334"), std::string::npos);
  }
  EXPECT_NE(w.text.find("lidar \"rear left\": weakest direction exceeds"), std::string::npos);
  EXPECT_NE(w.html.find("lidar &quot;rear left&quot;: weakest direction exceeds"), std::string::npos);
  // The summary table opens both reports.
  EXPECT_LT(w.text.find("SUMMARY"), w.text.find("LIDAR "));
  EXPECT_LT(w.html.find("<h2>Summary</h2>"), w.html.find("<h2>Lidar "));
  EXPECT_LT(w.html.find("<h2>Summary</h2>"), w.html.find("<img"));
}

TEST(Report, ZoomFindsTheMisalignedSharedPlanes) {
  MergedClouds before, after;
  test::syntheticClouds(&before, &after);
  const std::vector<io::SharedPlane> planes = io::thickestSharedPlanes(before, after);
  ASSERT_FALSE(planes.empty());
  for (const io::SharedPlane& p : planes) {
    EXPECT_GE(p.lidars.size(), 2u);
    // After: only the 2 mm point noise; before: lidars 1, 2 displaced by up to 6 cm / 2 deg.
    EXPECT_LT(p.thickness_after_m, 0.004);
    EXPECT_GT(p.thickness_before_m, 5.0 * p.thickness_after_m);
    EXPECT_NEAR(p.normal_W.norm(), 1.0, 1e-9);
  }
  // The clouds with the same misalignment in after: the thickness shows up there instead.
  const std::vector<io::SharedPlane> swapped = io::thickestSharedPlanes(after, before);
  for (const io::SharedPlane& p : swapped) EXPECT_GT(p.thickness_after_m, p.thickness_before_m);
}

TEST(Report, InverseCovarianceIsTheFirstOrderOne) {
  std::mt19937 rng(3);
  const SE3 T = test::randomPose(rng, 1.0, 1.0);
  const Mat6 cov = test::randomSpd(rng, 1.0);
  const io::report::TransformView inv = io::report::inverseViewOf(T, cov);
  // A small perturbation d of T moves T^-1 by d' with (T [+] d)^-1 = T^-1 [+] d'; d' is linear in d
  // with the matrix J, and the inverse's covariance must be J cov J^T.
  Mat6 J;
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vec6 d = Vec6::Zero();
    d(i) = h;
    const Vec6 plus = boxminus(boxplus(T, d).inverse(), T.inverse());
    const Vec6 minus = boxminus(boxplus(T, -d).inverse(), T.inverse());
    J.col(i) = (plus - minus) / (2 * h);
  }
  EXPECT_LT((inv.covariance - J * cov * J.transpose()).norm(), 1e-6 * cov.norm());
  EXPECT_LT((inv.T.matrix() - T.inverse().matrix()).norm(), 1e-12);
}

TEST(Report, EmptyCloudsStillGiveAReport) {
  const CalibrationResult r = test::syntheticResult();
  const fs::path dir = test::freshDir("report_empty");
  MergedClouds none;
  io::writeReport(r, none, none, dir.string());
  const std::string html = test::readFile(dir / "report.html");
  EXPECT_NE(html.find("No merged point clouds were given"), std::string::npos);
  EXPECT_EQ(html.find("id=\"map_top_after\""), std::string::npos);
  EXPECT_NE(html.find("id=\"thickness_histogram\""), std::string::npos);
  MergedClouds bad;
  bad.points_W.resize(3, 2);
  bad.lidar = {0, 5};
  bad.lidar_names = {"top"};
  EXPECT_THROW(io::writeReport(r, bad, none, dir.string()), Error);
}

TEST(MergedCloud, PcdHasThePointsIntensityAndLidarIndex) {
  MergedClouds before, after;
  test::syntheticClouds(&before, &after, 400);
  const fs::path dir = test::freshDir("merged_pcd");
  const fs::path path = dir / "merged_after.pcd";
  io::writeMergedPcd(path.string(), after);
  // x y z intensity through rigcal's own PCD reader.
  const PointFileResult read = readPointFile(path.string());
  ASSERT_EQ(read.scan.size(), after.size());
  EXPECT_EQ(read.scan.points, after.points_W);
  EXPECT_EQ(read.scan.intensity, after.intensity);
  EXPECT_NE(std::find(read.stats.fields.begin(), read.stats.fields.end(), "lidar"), read.stats.fields.end());
  // The lidar field: the last 4 bytes of each 20-byte record.
  const std::string bytes = test::readFile(path);
  const std::size_t body = bytes.find("DATA binary\n") + 12;
  ASSERT_EQ(bytes.size() - body, after.size() * 20);
  for (std::size_t i = 0; i < after.size(); ++i) {
    std::int32_t k;
    std::memcpy(&k, bytes.data() + body + i * 20 + 16, 4);
    ASSERT_EQ(k, after.lidar[i]) << i;
  }
  EXPECT_NE(bytes.find("# lidars: top yes rear left"), std::string::npos);
  MergedClouds bad = after;
  bad.lidar.pop_back();
  EXPECT_THROW(io::writeMergedPcd((dir / "bad.pcd").string(), bad), Error);
}

TEST(Outputs, WriteOutputsWritesEveryFileOfOut) {
  const CalibrationResult r = test::syntheticResult();
  MergedClouds before, after;
  test::syntheticClouds(&before, &after, 600);
  const fs::path dir = test::freshDir("outputs_all");
  const std::vector<std::string> written = io::writeOutputs(r, before, after, dir.string());
  std::vector<std::string> names;
  for (const std::string& p : written) names.push_back(fs::path(p).filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"results.yaml", "results.json", "poses.txt", "lidars.urdf",
                                             "static_transforms.launch.py", "sensor_kit_calibration.yaml",
                                             "merged_before.pcd", "merged_after.pcd", "report.txt", "report.html"}));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, written.size());  // nothing else in OUT
}
