// _pcl_ipd: the engine for Python (pcl_ipd/__init__.py is the public face). Points are read
// straight from the caller's array into the engine's input (the one conversion), the faces and
// per-point arrays are handed back without copies, and the run releases the GIL.
#include <pcl_ipd/engine/organized.h>
#include <pcl_ipd/engine/reconstruct.h>

#include "bindings.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

constexpr double kDegree = pcl_ipd::kPi / 180.0;

// An (N, 3) array of any real dtype and strides into engine points; float32 and float64 are read
// in place, other dtypes through one numpy cast.
std::vector<Eigen::Vector3d> toPoints(const py::handle& obj, const char* what) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::value_error(std::string(what) + " must be an array of shape (N, 3)");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(what) + " must have shape (N, 3), got " +
                          std::string(py::str(a.attr("shape"))));
  // The engine indexes points with int: refuse more before allocating for them.
  if (a.shape(0) > std::numeric_limits<int>::max())
    throw py::value_error(std::string(what) + " has more rows than the engine can index");
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(a.shape(0)));
  const auto read = [&](auto view) {
    for (py::ssize_t i = 0; i < view.shape(0); ++i)
      out[i] = Eigen::Vector3d(view(i, 0), view(i, 1), view(i, 2));
  };
  if (py::isinstance<py::array_t<float>>(a))
    read(a.cast<py::array_t<float>>().unchecked<2>());
  else if (py::isinstance<py::array_t<double>>(a))
    read(a.cast<py::array_t<double>>().unchecked<2>());
  else if (a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u')
    read(py::array_t<double, py::array::forcecast>::ensure(a).unchecked<2>());
  else
    throw py::value_error(std::string(what) + " must hold real numbers");
  return out;
}

// 3 finite numbers.
Eigen::Vector3d toVector(const py::handle& obj, const char* what) {
  std::vector<double> v;
  try {
    v = py::cast<std::vector<double>>(obj);
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(what) + " must be 3 numbers");
  }
  if (v.size() != 3) throw py::value_error(std::string(what) + " must have 3 numbers");
  const Eigen::Vector3d x(v[0], v[1], v[2]);
  if (!x.allFinite()) throw py::value_error(std::string(what) + " must be finite");
  return x;
}

// A real number, or a TypeError naming the option (pybind11 would take "3.5" for k, say).
double number(const py::handle& v) {
  if (!PyNumber_Check(v.ptr()) || PyBool_Check(v.ptr())) throw py::cast_error();
  return py::cast<double>(v);
}
int integer(const py::handle& v) {
  if (!PyIndex_Check(v.ptr()) || PyBool_Check(v.ptr())) throw py::cast_error();
  const long long x = py::cast<long long>(v);
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    throw py::value_error("value " + std::to_string(x) + " is out of range");
  return static_cast<int>(x);
}
bool flag(const py::handle& v) {
  if (!PyBool_Check(v.ptr())) throw py::cast_error();
  return v.ptr() == Py_True;
}

// One option into Parameters; py::cast_error for a value of the wrong type.
void setOption(pcl_ipd::Parameters& p, const std::string& k, const py::handle& value) {
  if (k == "k") {
    p.k_nearest = integer(value);
  } else if (k == "theta_deg") {
    p.theta = number(value) * kDegree;
  } else if (k == "energy") {
    const std::string e = py::cast<std::string>(value);
    if (e == "literal")
      p.energy = pcl_ipd::EnergyMode::Literal;
    else if (e == "half")
      p.energy = pcl_ipd::EnergyMode::HalfAngle;
    else
      throw py::value_error("energy must be 'literal' or 'half', got '" + e + "'");
  } else if (k == "min_angle_deg") {
    p.min_triangle_angle = number(value) * kDegree;
  } else if (k == "max_normal_deviation_deg") {
    p.max_normal_deviation = number(value) * kDegree;
  } else if (k == "preferred_max_fold_deg") {
    p.preferred_max_fold = number(value) * kDegree;
  } else if (k == "max_surface_deviation_deg") {
    p.max_surface_deviation = number(value) * kDegree;
  } else if (k == "retry_passes") {
    p.retry_passes = integer(value);
  } else if (k == "max_hole_edges") {
    p.max_hole_edges = integer(value);
  } else if (k == "min_tunnel_edges") {
    p.min_tunnel_edges = integer(value);
  } else if (k == "up") {
    p.up = toVector(value, "up");
  } else if (k == "use_input_normals") {
    p.use_input_normals = flag(value);
  } else if (k == "block_points") {
    p.block_points = integer(value);
  } else if (k == "viewpoint") {
    p.use_viewpoint = true;
    p.viewpoint = toVector(value, "viewpoint");
  } else if (k == "outward_centre") {
    p.use_outward_centre = true;
    p.outward_centre = toVector(value, "outward_centre");
  } else if (k == "min_view_angle_deg") {
    p.min_view_angle = number(value) * kDegree;
  } else if (k == "max_depth_jump") {
    p.max_depth_jump = number(value);
  } else if (k == "max_edge_length") {
    // a, (a, b) or (a, b, c): no edge longer than a + b r + c r^2
    std::vector<double> v;
    if (PyNumber_Check(value.ptr()))
      v.push_back(number(value));
    else
      for (const auto& x : py::cast<py::sequence>(value)) v.push_back(number(x));
    if (v.empty() || v.size() > 3)
      throw py::value_error("max_edge_length must be a, (a, b) or (a, b, c)");
    for (std::size_t i = 0; i < 3; ++i) p.max_edge_length[i] = i < v.size() ? v[i] : 0.0;
  } else {
    throw py::type_error("unknown option '" + k + "'");
  }
}

} // namespace

pcl_ipd::Parameters pcl_ipd_py::toParameters(const py::dict& options) {
  pcl_ipd::Parameters p;
  for (const auto& [key, value] : options) {
    const std::string k = py::cast<std::string>(key);
    if (value.is_none()) continue; // the engine's default
    try {
      setOption(p, k, value);
    } catch (const py::cast_error&) {
      throw py::type_error("option " + k + " cannot take " + std::string(py::repr(value)));
    }
  }
  if (const std::string bad = pcl_ipd::validateParameters(p); !bad.empty())
    throw py::value_error(bad);
  return p;
}

std::vector<std::array<int, 3>> pcl_ipd_py::toFaces(const py::handle& obj, const char* what,
                                                    std::int64_t points) {
  const py::array raw = py::array::ensure(obj);
  if (!raw || (raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u'))
    throw py::value_error(std::string(what) + " must be an integer array of faces of shape (M, 3)");
  const auto f = py::array_t<std::int64_t, py::array::forcecast>::ensure(raw);
  if (!f || f.ndim() != 2 || f.shape(1) != 3)
    throw py::value_error(std::string(what) + " must be an array of faces of shape (M, 3)");
  const auto v = f.unchecked<2>();
  std::vector<std::array<int, 3>> out(static_cast<std::size_t>(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    for (int s = 0; s < 3; ++s) {
      if (v(i, s) < 0 || v(i, s) >= points)
        throw py::value_error(std::string(what) + " face " + std::to_string(i) +
                              " indexes no point");
      out[i][s] = static_cast<int>(v(i, s));
    }
  return out;
}

std::vector<int> pcl_ipd_py::toIndices(const py::handle& obj, const char* what,
                                       std::int64_t points) {
  const py::array raw = py::array::ensure(obj);
  if (!raw || (raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u') || raw.ndim() != 1)
    throw py::value_error(std::string(what) + " must be a 1-d integer array of point indices");
  // The converted array must outlive the view into it.
  const auto converted = py::array_t<std::int64_t, py::array::forcecast>::ensure(raw);
  const auto f = converted.unchecked<1>();
  std::vector<int> out(static_cast<std::size_t>(f.shape(0)));
  for (py::ssize_t i = 0; i < f.shape(0); ++i) {
    if (f(i) < 0 || f(i) >= points)
      throw py::value_error(std::string(what) + " point " + std::to_string(i) +
                            " indexes no point");
    out[i] = static_cast<int>(f(i));
  }
  return out;
}

void pcl_ipd_py::raiseProblem(const std::string& message) {
  if (message.rfind("out of memory", 0) == 0 ||
      message.find(": out of memory") != std::string::npos)
    throw std::bad_alloc(); // MemoryError
  if (message.find("cannot read") != std::string::npos ||
      message.find("cannot write") != std::string::npos ||
      message.find("cannot rename") != std::string::npos) {
    PyErr_SetString(PyExc_OSError, message.c_str());
    throw py::error_already_set();
  }
  throw py::value_error(message);
}

namespace {
using pcl_ipd_py::handOver;
using pcl_ipd_py::toParameters;

// The progress callback the engine gets: with the GIL held, Ctrl-C (a pending KeyboardInterrupt)
// and the caller's callback can cancel; an exception from the latter is kept to be raised once
// the run is over.
struct ProgressBridge {
  explicit ProgressBridge(py::object callback) : user(std::move(callback)) {}
  py::object user;
  bool interrupted = false;
  std::optional<py::error_already_set> error;

  bool operator()(const pcl_ipd::Progress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) {
        PyErr_Clear();
        interrupted = true;
      } else {
        error.emplace();
      }
      return false;
    }
    if (user.is_none()) return true;
    try {
      py::dict d;
      d["stage"] = p.stage ? p.stage : "";
      d["done"] = p.done;
      d["total"] = p.total;
      d["triangles"] = p.triangles;
      const py::object go = user(d);
      if (go.is_none()) return true;
      const int truth = PyObject_IsTrue(go.ptr()); // as `if go:` reads it
      if (truth < 0) throw py::error_already_set();
      return truth != 0;
    } catch (py::error_already_set& e) {
      if (e.matches(PyExc_KeyboardInterrupt))
        interrupted = true;
      else
        error.emplace(std::move(e));
      return false;
    }
  }
};

py::dict report(pcl_ipd::Result& r, double engine_seconds, bool interrupted) {
  py::dict d;
  d["ok"] = r.ok;
  d["cancelled"] = r.cancelled;
  d["interrupted"] = interrupted;
  d["message"] = r.message;
  d["warnings"] = r.warnings;
  d["method"] = r.method;
  d["projection"] = r.projection;
  d["off_grid"] = r.off_grid;
  d["components"] = r.components;
  d["blocks"] = r.blocks;
  d["duplicates"] = r.duplicates;
  d["holes_filled"] = r.holes_filled;
  d["mean_spacing"] = r.mean_spacing;
  py::dict times;
  times["neighbours"] = r.times.neighbours;
  times["preparation"] = r.times.preparation;
  times["growth"] = r.times.growth;
  times["holes"] = r.times.holes;
  times["output"] = r.times.output;
  times["engine"] = engine_seconds;
  d["times"] = times;
  const auto n = static_cast<py::ssize_t>(r.states.size());
  static_assert(sizeof(pcl_ipd::PointState) == 1, "states are handed over as uint8");
  d["states"] = handOver<std::uint8_t>(std::move(r.states), {n});
  d["part_ids"] = handOver<std::int32_t>(std::move(r.part_ids), {n});
  py::list loops;
  for (auto& loop : r.boundary_loops) {
    const auto m = static_cast<py::ssize_t>(loop.size());
    loops.append(handOver<std::int32_t>(std::move(loop), {m}));
  }
  d["boundary_loops"] = loops;
  return d;
}

// The faces and the report; raises what the run could not do.
py::tuple finish(pcl_ipd::Result r, ProgressBridge& bridge, double seconds) {
  if (bridge.error) throw std::move(*bridge.error);
  if (!r.ok && !r.cancelled) pcl_ipd_py::raiseProblem(r.message);
  if (bridge.interrupted) r.message = "interrupted (Ctrl-C)";
  const auto m = static_cast<py::ssize_t>(r.triangles.size());
  static_assert(sizeof(std::array<int, 3>) == 3 * sizeof(std::int32_t), "faces are (M, 3) int32");
  py::array faces = handOver<std::int32_t>(std::move(r.triangles), {m, 3});
  return py::make_tuple(faces, report(r, seconds, bridge.interrupted));
}

// Runs `engine(callbacks)` without the GIL, timed, and turns its result into (faces, report).
template <class Engine> py::tuple runEngine(const py::object& progress, Engine engine) {
  ProgressBridge bridge(progress);
  pcl_ipd::EngineCallbacks callbacks;
  callbacks.progress = std::ref(bridge);
  pcl_ipd::Result r;
  const auto t0 = std::chrono::steady_clock::now();
  {
    py::gil_scoped_release nogil;
    r = engine(callbacks);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return finish(std::move(r), bridge, seconds);
}

py::tuple reconstruct(const py::object& points, const py::object& normals, const py::dict& options,
                      const py::object& progress, const py::object& mesh, bool trusted,
                      const py::object& finished, const py::object& viewpoints) {
  const std::vector<Eigen::Vector3d> pts = toPoints(points, "points");
  std::vector<Eigen::Vector3d> nrm;
  if (!normals.is_none()) {
    nrm = toPoints(normals, "normals");
    if (nrm.size() != pts.size()) throw py::value_error("normals must have one row per point");
  }
  std::vector<Eigen::Vector3d> vps;
  if (!viewpoints.is_none()) {
    vps = toPoints(viewpoints, "viewpoints");
    if (vps.size() != pts.size()) throw py::value_error("viewpoints must have one row per point");
  }
  const pcl_ipd::Parameters params = toParameters(options);
  pcl_ipd::GivenMesh given;
  given.trusted = trusted;
  if (!mesh.is_none())
    given.triangles = pcl_ipd_py::toFaces(mesh, "mesh", static_cast<std::int64_t>(pts.size()));
  if (!finished.is_none()) {
    if (mesh.is_none()) throw py::value_error("finished points need the mesh they belong to");
    given.finished =
        pcl_ipd_py::toIndices(finished, "finished", static_cast<std::int64_t>(pts.size()));
  }
  return runEngine(progress, [&](const pcl_ipd::EngineCallbacks& callbacks) {
    return pcl_ipd::resumeFromMesh(pts, nrm, given, params, callbacks, {}, vps);
  });
}

py::tuple reconstructImage(const py::object& points, const py::object& origin,
                           const py::object& orientation, const py::dict& options,
                           const py::object& progress) {
  py::array a = py::array::ensure(points);
  if (!a || a.ndim() != 3 || a.shape(2) != 3)
    throw py::value_error("an image of points must have shape (height, width, 3)");
  if (a.shape(0) * a.shape(1) > std::numeric_limits<int>::max())
    throw py::value_error("the image has more pixels than the engine can index");
  pcl_ipd::GridInput in;
  in.height = static_cast<int>(a.shape(0));
  in.width = static_cast<int>(a.shape(1));
  in.points = toPoints(a.attr("reshape")(py::make_tuple(-1, 3)), "points");
  in.sensor_origin = toVector(origin, "viewpoint");
  std::vector<double> q;
  try {
    q = py::cast<std::vector<double>>(orientation);
  } catch (const py::cast_error&) {
    throw py::type_error("orientation must be a quaternion (w, x, y, z)");
  }
  if (q.size() != 4) throw py::value_error("orientation must be a quaternion (w, x, y, z)");
  in.sensor_orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  pcl_ipd::Parameters params = toParameters(options);
  params.grid_mode = pcl_ipd::GridMode::Always;
  return runEngine(progress, [&](const pcl_ipd::EngineCallbacks& callbacks) {
    return pcl_ipd::triangulateGrid(in, params, callbacks);
  });
}

} // namespace

PYBIND11_MODULE(_pcl_ipd, m) {
  m.doc() = "pcl_ipd's engine; use the pcl_ipd package";
  m.def("reconstruct", &reconstruct, py::arg("points"), py::arg("normals"), py::arg("options"),
        py::arg("progress"), py::arg("mesh"), py::arg("trusted"), py::arg("finished"),
        py::arg("viewpoints"));
  m.def("reconstruct_image", &reconstructImage, py::arg("points"), py::arg("origin"),
        py::arg("orientation"), py::arg("options"), py::arg("progress"));
  pcl_ipd_py::bindSlabs(m);
  m.attr("point_states") =
      py::dict(py::arg("NONE") = static_cast<int>(pcl_ipd::PointState::None),
               py::arg("FREE") = static_cast<int>(pcl_ipd::PointState::Free),
               py::arg("FRONT") = static_cast<int>(pcl_ipd::PointState::Front),
               py::arg("BOUNDARY") = static_cast<int>(pcl_ipd::PointState::Boundary),
               py::arg("FIXED") = static_cast<int>(pcl_ipd::PointState::Fixed));
}
