// The Python module `rigcal` (docs/python.md). numpy in, numpy and dicts out:
//   config  = rigcal.load_config(path)           # a Config (the YAML, validated)
//   capture = rigcal.load_capture(config)        # dict: the recording as numpy arrays
//   result  = rigcal.calibrate(capture, config)  # dict: per lidar T_base_lidar (4x4), covariance (6x6), ...
// A capture dict: {"mode": "sweep"|"static", "base_poses": [(stamp_ns, 4x4), ...],
//   "lidars": [{"name": str, "initial_extrinsic": 4x4 | None, "noise": {"range_sigma_m", "angle_sigma_deg"} | None,
//               "scans": [{"stamp_ns": int, "points": (N, 3) float32, "intensity": (N,) | None,
//                          "time_s": (N,) | None}, ...]}, ...]}   (the base lidar first)
// Arrays cross through numpy's Python API (ascontiguousarray, frombuffer) and the buffer protocol,
// not pybind11's numpy C-API bindings, so the module works with numpy 1 and 2 alike.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "rigcal/core/error.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/pipeline/calibrate.h"
#include "rigcal/version.h"

namespace py = pybind11;

namespace rigcal::python {

namespace {

py::module_ numpy() { return py::module_::import("numpy"); }

// A C-contiguous copy of `obj` as numpy dtype T (float32 / float64), with its buffer.
template <typename T>
py::buffer_info contiguous(const py::handle& obj, py::object* keep) {
  *keep = numpy().attr("ascontiguousarray")(obj, py::arg("dtype") = sizeof(T) == 4 ? "float32" : "float64");
  return py::cast<py::buffer>(*keep).request();
}

// A new (writable) numpy array of dtype T and `shape` holding a copy of `data`.
template <typename T>
py::object ndarray(const T* data, const std::vector<py::ssize_t>& shape) {
  py::ssize_t n = 1;
  for (const auto d : shape) n *= d;
  const py::bytes bytes(reinterpret_cast<const char*>(data), static_cast<std::size_t>(n) * sizeof(T));
  return numpy()
      .attr("frombuffer")(bytes, py::arg("dtype") = sizeof(T) == 4 ? "float32" : "float64")
      .attr("reshape")(py::tuple(py::cast(shape)))
      .attr("copy")();
}

template <int R, int C>
py::object matrixToNumpy(const Eigen::Matrix<double, R, C>& m) {
  const Eigen::Matrix<double, R, C, Eigen::RowMajor> row_major = m;
  return ndarray(row_major.data(), {R, C});
}

Eigen::Matrix4d matrix4(const py::handle& h, const std::string& what) {
  py::object keep;
  const py::buffer_info b = contiguous<double>(h, &keep);
  if (b.ndim != 2 || b.shape[0] != 4 || b.shape[1] != 4) throw py::value_error(what + ": expected a 4x4 matrix");
  return Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(static_cast<const double*>(b.ptr));
}

py::object toNumpy(const Eigen::Matrix3Xf& points) {
  // Column-major 3 x N is row-major N x 3.
  return ndarray(points.data(), {static_cast<py::ssize_t>(points.cols()), 3});
}

py::object vectorOrNone(const std::vector<float>& v) {
  if (v.empty()) return py::none();
  return ndarray(v.data(), {static_cast<py::ssize_t>(v.size())});
}

std::vector<float> floatVector(const py::handle& h, std::size_t n, const std::string& what) {
  if (h.is_none()) return {};
  py::object keep;
  const py::buffer_info b = contiguous<float>(h, &keep);
  if (b.ndim != 1 || static_cast<std::size_t>(b.shape[0]) != n)
    throw py::value_error(what + ": expected shape (" + std::to_string(n) + ",)");
  const float* p = static_cast<const float*>(b.ptr);
  return std::vector<float>(p, p + n);
}

SE3 se3FromMatrix(const Eigen::Matrix4d& m) {
  SE3 T = SE3::Identity();
  T.matrix() = m;
  return T;
}

py::dict toDict(const Capture& cap) {
  py::list lidars;
  for (const LidarRecording& l : cap.lidars) {
    py::list scans;
    for (const Scan& s : l.scans) {
      py::dict d;
      d["stamp_ns"] = s.stamp_ns;
      d["points"] = toNumpy(s.points);
      d["intensity"] = vectorOrNone(s.intensity);
      d["time_s"] = vectorOrNone(s.time_s);
      scans.append(d);
    }
    py::dict d;
    d["name"] = l.name;
    d["initial_extrinsic"] = l.initial_extrinsic ? matrixToNumpy<4, 4>(l.initial_extrinsic->matrix()) : py::none();
    if (l.noise) {
      py::dict n;
      n["range_sigma_m"] = l.noise->range_sigma_m;
      n["angle_sigma_deg"] = l.noise->angle_sigma_deg;
      d["noise"] = n;
    } else {
      d["noise"] = py::none();
    }
    d["scans"] = scans;
    lidars.append(d);
  }
  py::list poses;
  for (const StampedPose& p : cap.base_poses) poses.append(py::make_tuple(p.stamp_ns, matrixToNumpy<4, 4>(p.T_W_B.matrix())));
  py::dict out;
  out["mode"] = cap.mode == CaptureMode::kStatic ? "static" : "sweep";
  out["lidars"] = lidars;
  out["base_poses"] = poses;
  return out;
}

Capture fromDict(const py::dict& d) {
  Capture cap;
  cap.source = "python";
  const std::string mode = d.contains("mode") ? py::cast<std::string>(d["mode"]) : "sweep";
  if (mode != "sweep" && mode != "static") throw py::value_error("mode: expected 'sweep' or 'static', got '" + mode + "'");
  cap.mode = mode == "static" ? CaptureMode::kStatic : CaptureMode::kSweep;
  if (d.contains("base_poses")) {
    for (const py::handle& p : py::cast<py::list>(d["base_poses"])) {
      const py::tuple t = py::cast<py::tuple>(p);
      if (t.size() != 2) throw py::value_error("base_poses: expected (stamp_ns, 4x4) tuples");
      cap.base_poses.push_back({py::cast<std::int64_t>(t[0]), se3FromMatrix(matrix4(t[1], "base_poses"))});
    }
    cap.base_poses_source = "python base_poses";
  }
  for (const py::handle& lh : py::cast<py::list>(d["lidars"])) {
    const py::dict l = py::cast<py::dict>(lh);
    LidarRecording rec;
    rec.name = py::cast<std::string>(l["name"]);
    rec.source = "python lidar " + rec.name;
    if (l.contains("initial_extrinsic") && !l["initial_extrinsic"].is_none())
      rec.initial_extrinsic = se3FromMatrix(matrix4(l["initial_extrinsic"], "lidar " + rec.name + ": initial_extrinsic"));
    if (cap.lidars.empty()) rec.initial_extrinsic = SE3::Identity();  // the base
    if (l.contains("noise") && !l["noise"].is_none()) {
      const py::dict n = py::cast<py::dict>(l["noise"]);
      LidarNoiseSettings ns;
      if (n.contains("range_sigma_m")) ns.range_sigma_m = py::cast<double>(n["range_sigma_m"]);
      if (n.contains("angle_sigma_deg")) ns.angle_sigma_deg = py::cast<double>(n["angle_sigma_deg"]);
      rec.noise = ns;
    }
    for (const py::handle& sh : py::cast<py::list>(l["scans"])) {
      const py::dict s = py::cast<py::dict>(sh);
      Scan scan;
      scan.stamp_ns = py::cast<std::int64_t>(s["stamp_ns"]);
      py::object keep;
      const py::buffer_info p = contiguous<float>(s["points"], &keep);
      if (p.ndim != 2 || p.shape[1] != 3) throw py::value_error("lidar " + rec.name + ": points must be (N, 3)");
      const auto n = static_cast<std::size_t>(p.shape[0]);
      scan.points = Eigen::Map<const Eigen::Matrix<float, 3, Eigen::Dynamic>>(static_cast<const float*>(p.ptr), 3,
                                                                              p.shape[0]);
      if (s.contains("intensity")) scan.intensity = floatVector(s["intensity"], n, "lidar " + rec.name + ": intensity");
      if (s.contains("time_s")) scan.time_s = floatVector(s["time_s"], n, "lidar " + rec.name + ": time_s");
      rec.points += static_cast<std::int64_t>(n);
      rec.scans.push_back(std::move(scan));
    }
    rec.files = static_cast<int>(rec.scans.size());
    cap.lidars.push_back(std::move(rec));
  }
  return cap;
}

py::dict observabilityDict(const Observability& o) {
  py::dict d;
  d["weakest_direction"] = ndarray(o.weakest_direction.data(), {6});
  d["weakest_stddev"] = o.weakest_stddev;
  d["weakest_is_rotation"] = o.weakest_is_rotation;
  d["ok"] = o.ok;
  d["description"] = o.description;
  d["weak_axes"] = o.weak_axes;
  return d;
}

py::dict toDict(const CalibrationResult& r) {
  py::dict lidars;
  for (const LidarResult& l : r.lidars) {
    py::dict d;
    d["T_base_lidar"] = matrixToNumpy<4, 4>(l.T_base_lidar.matrix());
    d["T_base_lidar_initial"] = matrixToNumpy<4, 4>(l.T_base_lidar_initial.matrix());
    d["covariance"] = matrixToNumpy<6, 6>(l.covariance);
    d["covariance_laplace"] = matrixToNumpy<6, 6>(l.covariance_laplace);
    py::dict terms;
    terms["point_noise"] = matrixToNumpy<6, 6>(l.covariance_point_noise);
    terms["jackknife"] = matrixToNumpy<6, 6>(l.covariance_jackknife);
    terms["association"] = matrixToNumpy<6, 6>(l.covariance_association);
    terms["consider"] = matrixToNumpy<6, 6>(l.covariance_consider);
    d["covariance_terms"] = terms;
    d["limited_by"] = l.limited_by;
    d["observability"] = observabilityDict(l.observability);
    d["residual_rms_m_before"] = l.residual_rms_m_before;
    d["residual_rms_m"] = l.residual_rms_m;
    d["noise_sigma_m"] = l.noise_sigma_m;
    d["features"] = l.features;
    d["points"] = l.points;
    d["scans"] = l.scans;
    lidars[py::str(l.name)] = d;
  }
  py::list poses;
  for (std::size_t j = 0; j < r.T_W_B.size(); ++j)
    poses.append(py::make_tuple(r.keyframe_stamps_ns[j], matrixToNumpy<4, 4>(r.T_W_B[j].matrix())));
  py::dict out;
  out["rigcal_version"] = r.rigcal_version;
  out["status"] = toString(r.status);
  out["base_lidar"] = r.base_lidar;
  out["lidars"] = lidars;
  out["base_poses"] = poses;
  out["iterations"] = r.iterations;
  out["cost"] = py::dict(py::arg("initial") = r.cost_initial, py::arg("final") = r.cost_final);
  out["warnings"] = r.warnings;
  return out;
}

}  // namespace

}  // namespace rigcal::python

PYBIND11_MODULE(rigcal, m) {
  using namespace rigcal;
  using rigcal::python::toDict;
  using rigcal::python::fromDict;
  m.doc() = "rigcal: target-free extrinsic calibration of multi-lidar rigs (docs/python.md)";
  m.attr("__version__") = RIGCAL_VERSION;
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);

  py::class_<Config>(m, "Config", "A loaded and validated calibration config (docs/config.md).")
      .def_readonly("source_path", &Config::source_path)
      .def_readwrite("data_dir", &Config::data_dir, "the sweep directory (key `data`, resolved)")
      .def_readonly("base_lidar", &Config::base_lidar)
      .def("dump", &dumpConfig, "the resolved config as YAML");
  m.def("load_config", &loadConfig, py::arg("path"), "Loads and validates a config file; raises rigcal.Error.");
  m.def(
      "load_capture", [](const Config& c) { return toDict(io::loadCapture(c)); }, py::arg("config"),
      "Reads the config's recording into a capture dict of numpy arrays.");
  m.def(
      "calibrate",
      [](const py::dict& capture, const Config* config, int num_threads) {
        Capture cap = fromDict(capture);
        CalibrateSettings settings = config ? io::calibrateSettings(*config) : CalibrateSettings{};
        if (num_threads > 0) settings.num_threads = num_threads;
        CalibrationResult result;
        {
          py::gil_scoped_release release;
          result = calibrate(std::move(cap), settings).result;
        }
        return toDict(result);
      },
      py::arg("capture"), py::arg("config") = nullptr, py::arg("num_threads") = 0,
      "Calibrates a capture dict with the config's settings (defaults without one); returns the result dict.");
}
