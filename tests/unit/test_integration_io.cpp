// Integration snippets (io/integration_io.h): the URDF parses as XML (python3 xml.dom.minidom) and
// its joint origins give back T_base_lidar; the ROS 2 launch file compiles and, run against stub
// launch / launch_ros modules, publishes exactly T_base_lidar per lidar; the Autoware YAML parses
// with yaml-cpp and gives back every extrinsic.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "rigcal/io/integration_io.h"
#include "test_results_io_fixture.h"

namespace fs = std::filesystem;
using namespace rigcal;

namespace {

int run(const std::string& command) { return std::system(command.c_str()); }

const LidarResult& lidarNamed(const CalibrationResult& r, const std::string& name) {
  for (const LidarResult& l : r.lidars) {
    if (l.name == name) return l;
  }
  ADD_FAILURE() << "no lidar " << name;
  return r.lidars.front();
}

// name -> 6 numbers, one "name|a b c d e f" line each.
std::map<std::string, std::vector<double>> readLines(const fs::path& p) {
  std::map<std::string, std::vector<double>> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    const std::size_t bar = line.find('|');
    if (bar == std::string::npos) continue;
    std::istringstream values(line.substr(bar + 1));
    std::vector<double> v;
    for (double x; values >> x;) v.push_back(x);
    out[line.substr(0, bar)] = v;
  }
  return out;
}

}  // namespace

TEST(IntegrationIo, WritesTheThreeFiles) {
  const CalibrationResult r = test::syntheticResult();
  const fs::path dir = test::freshDir("integration_files");
  const std::vector<std::string> written = io::writeIntegrationFiles(r, dir.string());
  ASSERT_EQ(written.size(), 3u);
  for (const std::string& p : written) EXPECT_GT(fs::file_size(p), 100u) << p;
  EXPECT_TRUE(fs::exists(dir / "lidars.urdf"));
  EXPECT_TRUE(fs::exists(dir / "static_transforms.launch.py"));
  EXPECT_TRUE(fs::exists(dir / "sensor_kit_calibration.yaml"));
}

TEST(IntegrationIo, UrdfParsesAsXmlAndItsJointsAreTheExtrinsics) {
  const CalibrationResult r = test::syntheticResult();
  const fs::path dir = test::freshDir("integration_urdf");
  io::writeIntegrationFiles(r, dir.string());
  const fs::path script = dir / "urdf.py", out = dir / "urdf.txt";
  std::ofstream(script) << "import sys, xml.dom.minidom\n"
                           "doc = xml.dom.minidom.parse(sys.argv[1])\n"
                           "robot = doc.documentElement\n"
                           "assert robot.tagName == 'robot'\n"
                           "links = [l.getAttribute('name') for l in doc.getElementsByTagName('link')]\n"
                           "print('links|' + ' '.join(str(i) for i in range(len(links))))\n"
                           "for j in doc.getElementsByTagName('joint'):\n"
                           "    assert j.getAttribute('type') == 'fixed'\n"
                           "    parent = j.getElementsByTagName('parent')[0].getAttribute('link')\n"
                           "    child = j.getElementsByTagName('child')[0].getAttribute('link')\n"
                           "    assert parent in links and child in links\n"
                           "    o = j.getElementsByTagName('origin')[0]\n"
                           "    print(parent + '>' + child + '|' + o.getAttribute('xyz') + ' ' + o.getAttribute('rpy'))\n";
  ASSERT_EQ(run("python3 '" + script.string() + "' '" + (dir / "lidars.urdf").string() + "' > '" + out.string() + "'"), 0);
  const auto joints = readLines(out);
  EXPECT_EQ(joints.at("links").size(), r.lidars.size());
  EXPECT_EQ(joints.size(), r.lidars.size());  // "links" + one joint per non-base lidar
  for (const LidarResult& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const std::vector<double>& v = joints.at(r.base_lidar + ">" + l.name);
    ASSERT_EQ(v.size(), 6u);
    // URDF rpy: fixed-axis roll, pitch, yaw = R = Rz(yaw) Ry(pitch) Rx(roll).
    const Mat3 R = (Eigen::AngleAxisd(v[5], Vec3::UnitZ()) * Eigen::AngleAxisd(v[4], Vec3::UnitY()) *
                    Eigen::AngleAxisd(v[3], Vec3::UnitX())).toRotationMatrix();
    EXPECT_LT((R - l.T_base_lidar.rotation()).norm(), 1e-12) << l.name;
    EXPECT_LT((Vec3(v[0], v[1], v[2]) - l.T_base_lidar.translation()).norm(), 1e-15) << l.name;
  }
}

TEST(IntegrationIo, LaunchFileCompilesAndPublishesTheExtrinsics) {
  const CalibrationResult r = test::syntheticResult();
  const fs::path dir = test::freshDir("integration_launch");
  io::writeIntegrationFiles(r, dir.string());
  const fs::path launch = dir / "static_transforms.launch.py";
  ASSERT_EQ(run("python3 -m py_compile '" + launch.string() + "'"), 0);

  // Stub ROS 2 modules: Node records its arguments, LaunchDescription its entities.
  fs::create_directories(dir / "stub" / "launch_ros");
  fs::create_directories(dir / "stub" / "launch");
  std::ofstream(dir / "stub" / "launch" / "__init__.py") << "class LaunchDescription:\n"
                                                            "    def __init__(self, entities):\n"
                                                            "        self.entities = entities\n";
  std::ofstream(dir / "stub" / "launch_ros" / "__init__.py").close();
  std::ofstream(dir / "stub" / "launch_ros" / "actions.py") << "class Node:\n"
                                                               "    def __init__(self, **kw):\n"
                                                               "        self.kw = kw\n";
  const fs::path script = dir / "run.py", out = dir / "launch.txt";
  std::ofstream(script) << "import importlib.util, sys\n"
                           "sys.path.insert(0, sys.argv[2])\n"
                           "spec = importlib.util.spec_from_file_location('l', sys.argv[1])\n"
                           "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)\n"
                           "for n in m.generate_launch_description().entities:\n"
                           "    assert n.kw['package'] == 'tf2_ros'\n"
                           "    assert n.kw['executable'] == 'static_transform_publisher'\n"
                           "    assert all(c.isalnum() or c == '_' for c in n.kw['name']), n.kw['name']\n"
                           "    a = n.kw['arguments']\n"
                           "    d = dict(zip(a[0::2], a[1::2]))\n"
                           "    print(d['--frame-id'] + '>' + d['--child-frame-id'] + '|' + ' '.join(\n"
                           "        d[k] for k in ['--x', '--y', '--z', '--qx', '--qy', '--qz', '--qw']))\n";
  ASSERT_EQ(run("python3 '" + script.string() + "' '" + launch.string() + "' '" + (dir / "stub").string() + "' > '" +
                out.string() + "'"),
            0);
  const auto tfs = readLines(out);
  EXPECT_EQ(tfs.size(), r.lidars.size() - 1);
  for (const LidarResult& l : r.lidars) {
    if (l.name == r.base_lidar) continue;
    const std::vector<double>& v = tfs.at(r.base_lidar + ">" + l.name);
    ASSERT_EQ(v.size(), 7u);
    EXPECT_LT((Vec3(v[0], v[1], v[2]) - l.T_base_lidar.translation()).norm(), 1e-15);
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((q.toRotationMatrix() - l.T_base_lidar.rotation()).norm(), 1e-12) << l.name;
  }
}

TEST(IntegrationIo, AutowareYamlGivesBackEveryExtrinsic) {
  const CalibrationResult r = test::syntheticResult();
  io::IntegrationSettings s;
  s.frame_suffix = "_base_link";
  const YAML::Node y = YAML::Load(io::autowareCalibrationText(r, s));
  ASSERT_TRUE(y.IsMap());
  ASSERT_EQ(y.size(), 1u);
  const YAML::Node sensors = y[r.base_lidar + "_base_link"];
  ASSERT_TRUE(sensors.IsMap());
  EXPECT_EQ(sensors.size(), r.lidars.size() - 1);
  for (const auto& kv : sensors) {
    const std::string frame = kv.first.as<std::string>();
    ASSERT_GT(frame.size(), 10u);
    const LidarResult& l = lidarNamed(r, frame.substr(0, frame.size() - 10));
    const YAML::Node e = kv.second;
    EXPECT_EQ(e.size(), 6u);
    const Mat3 R = rotationFromRpy(Vec3(e["roll"].as<double>(), e["pitch"].as<double>(), e["yaw"].as<double>()));
    EXPECT_LT((R - l.T_base_lidar.rotation()).norm(), 1e-12) << frame;
    EXPECT_EQ(Vec3(e["x"].as<double>(), e["y"].as<double>(), e["z"].as<double>()), l.T_base_lidar.translation());
  }
}

TEST(IntegrationIo, NamesThatNeedEscapingStayValid) {
  CalibrationResult r = test::syntheticResult();
  r.lidars[1].name = "a<b>&'q\"";
  const fs::path dir = test::freshDir("integration_escape");
  io::writeIntegrationFiles(r, dir.string());
  EXPECT_EQ(run("python3 -c \"import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])\" '" +
                (dir / "lidars.urdf").string() + "'"),
            0);
  EXPECT_EQ(run("python3 -m py_compile '" + (dir / "static_transforms.launch.py").string() + "'"), 0);
  const YAML::Node y = YAML::LoadFile((dir / "sensor_kit_calibration.yaml").string());
  EXPECT_TRUE(y["top"]["a<b>&'q\""].IsMap());
}
