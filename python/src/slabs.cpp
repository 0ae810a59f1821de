// The slab and seam tasks of apps/slab_tasks.h for Python: pcl_ipd/distributed.py runs them as
// Dask tasks. A plan pickles, so that it travels to the workers; rims and faces are (M, 3) int32
// arrays of point ids; every task releases the GIL while it reads and meshes.
#include "bindings.h"

#include <slab_tasks.h>

#include <pybind11/stl.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <tuple>

namespace pcl_ipd_py {
namespace {

using pcl_ipd_cli::Rim;
using pcl_ipd_cli::SlabPlan;
using pcl_ipd_cli::Tri;

static_assert(sizeof(Tri) == 3 * sizeof(std::int32_t), "faces are (M, 3) int32");

py::array faces(std::vector<Tri>&& tris) {
  const auto m = static_cast<py::ssize_t>(tris.size());
  return handOver<std::int32_t>(std::move(tris), {m, 3});
}

// Faces of point ids back from numpy (as mesh_slab made them, or anything else, checked).
std::vector<Tri> toTris(const py::object& obj, const char* what) {
  const auto a = py::array_t<std::int64_t, py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(what) + " must be faces of shape (M, 3)");
  const auto v = a.unchecked<2>();
  std::vector<Tri> out(static_cast<std::size_t>(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    for (int s = 0; s < 3; ++s) {
      if (v(i, s) < 0 || v(i, s) > std::numeric_limits<std::int32_t>::max())
        throw py::value_error(std::string(what) + " face " + std::to_string(i) +
                              " indexes no point");
      out[i][s] = static_cast<std::uint32_t>(v(i, s));
    }
  return out;
}

Rim toRim(const py::object& rim) {
  const auto t = py::cast<py::tuple>(rim);
  if (t.size() != 2) throw py::value_error("a rim is (faces, finished)");
  Rim out;
  out.triangles = toTris(t[0], "rim");
  const auto f = py::array_t<std::int64_t, py::array::forcecast>::ensure(t[1]);
  if (!f || f.ndim() != 1) throw py::value_error("a rim's finished points must be 1-d");
  const auto v = f.unchecked<1>();
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    if (v(i) < 0 || v(i) > std::numeric_limits<std::int32_t>::max())
      throw py::value_error("a rim's finished point indexes no point");
    out.finished.push_back(static_cast<std::uint32_t>(v(i)));
  }
  return out;
}

py::tuple fromRim(Rim&& rim) {
  const auto n = static_cast<py::ssize_t>(rim.finished.size());
  return py::make_tuple(faces(std::move(rim.triangles)),
                        handOver<std::uint32_t>(std::move(rim.finished), {n}));
}

// A task's failure: a file it cannot read is OSError, the rest ValueError.
[[noreturn]] void raise(const std::string& problem) {
  if (problem.find("cannot read") != std::string::npos ||
      problem.find("cannot write") != std::string::npos ||
      problem.find("No such file") != std::string::npos) {
    PyErr_SetString(PyExc_OSError, problem.c_str());
    throw py::error_already_set();
  }
  throw py::value_error(problem);
}

py::tuple planState(const SlabPlan& p) {
  std::vector<std::pair<double, double>> seams;
  for (const auto& s : p.seams) seams.emplace_back(s.cut, s.spacing);
  return py::make_tuple(p.paths, p.axis, seams, p.slab_points, p.slab_loaded, p.chunk_range,
                        p.points, p.usable, p.warnings,
                        py::make_tuple(p.centroid.x(), p.centroid.y(), p.centroid.z()));
}

SlabPlan planFromState(const py::tuple& t) {
  if (t.size() != 10) throw py::value_error("not a pickled SlabPlan");
  SlabPlan p;
  p.paths = t[0].cast<std::vector<std::string>>();
  p.axis = t[1].cast<int>();
  for (const auto& [cut, spacing] : t[2].cast<std::vector<std::pair<double, double>>>())
    p.seams.push_back({cut, spacing});
  p.slab_points = t[3].cast<std::vector<std::uint64_t>>();
  p.slab_loaded = t[4].cast<std::vector<std::uint64_t>>();
  p.chunk_range = t[5].cast<std::vector<std::pair<double, double>>>();
  p.points = t[6].cast<std::uint64_t>();
  p.usable = t[7].cast<std::uint64_t>();
  p.warnings = t[8].cast<std::vector<std::string>>();
  const auto c = t[9].cast<std::tuple<double, double, double>>();
  p.centroid = Eigen::Vector3d(std::get<0>(c), std::get<1>(c), std::get<2>(c));
  return p;
}

SlabPlan planSlabs(const std::vector<std::string>& paths, std::uint64_t slab_points) {
  SlabPlan plan;
  std::string problem;
  {
    py::gil_scoped_release nogil;
    problem = pcl_ipd_cli::planSlabs(paths, slab_points, plan);
  }
  if (!problem.empty()) raise(problem);
  return plan;
}

py::dict meshSlab(const SlabPlan& plan, int s, const py::dict& options) {
  const pcl_ipd::Parameters params = toParameters(options);
  pcl_ipd_cli::SlabMesh out;
  std::string problem;
  {
    py::gil_scoped_release nogil;
    problem = pcl_ipd_cli::meshSlab(plan, s, params, {}, out);
  }
  if (!problem.empty()) raise(problem);
  py::dict d;
  d["written"] = faces(std::move(out.written));
  d["before"] = fromRim(std::move(out.before));
  d["after"] = fromRim(std::move(out.after));
  d["loaded"] = out.loaded;
  d["seconds"] = out.seconds;
  d["warnings"] = out.warnings;
  return d;
}

py::dict stitchSeam(const SlabPlan& plan, int j, const py::object& left, const py::object& right,
                    const py::dict& options) {
  const pcl_ipd::Parameters params = toParameters(options);
  const Rim l = toRim(left), r = toRim(right);
  pcl_ipd_cli::SeamMesh out;
  std::string problem;
  {
    py::gil_scoped_release nogil;
    problem = pcl_ipd_cli::stitchSeam(plan, j, l, r, params, {}, out);
  }
  if (!problem.empty()) raise(problem);
  py::dict d;
  d["triangles"] = faces(std::move(out.triangles));
  d["loaded"] = out.loaded;
  d["seconds"] = out.seconds;
  d["warnings"] = out.warnings;
  return d;
}

// The output file, written as the faces come in; it appears only once finish() succeeds.
class Stream {
public:
  explicit Stream(const std::string& output) : stream_(output) {
    if (std::string e = stream_.open(); !e.empty()) raise(e);
  }
  void add(const py::object& tris) {
    const std::vector<Tri> t = toTris(tris, "faces");
    for (const Tri& x : t)
      if (!stream_.add(x)) raise("cannot write '" + stream_.scratch() + "' (disk full?)");
  }
  std::uint64_t count() const { return stream_.count(); }
  void finish(const std::vector<std::string>& paths, const std::string& comment) {
    pcl_ipd_cli::PointSource source;
    std::string e = pcl_ipd_cli::openPointSource(paths, source);
    if (e.empty()) {
      py::gil_scoped_release nogil;
      e = stream_.finish(source, comment);
    }
    if (!e.empty()) raise(e);
  }

private:
  pcl_ipd_cli::FaceStream stream_;
};

} // namespace

void bindSlabs(py::module_& m) {
  py::class_<SlabPlan>(m, "SlabPlan")
      .def_readonly("paths", &SlabPlan::paths)
      .def_readonly("axis", &SlabPlan::axis)
      .def_property_readonly("slabs", &SlabPlan::slabs)
      .def_property_readonly("seams",
                             [](const SlabPlan& p) {
                               std::vector<std::tuple<double, double, double, double>> out;
                               for (const auto& s : p.seams)
                                 out.emplace_back(s.cut, s.spacing, s.before(), s.after());
                               return out;
                             })
      .def_readonly("slab_points", &SlabPlan::slab_points)
      .def_readonly("slab_loaded", &SlabPlan::slab_loaded)
      .def_readonly("points", &SlabPlan::points)
      .def_readonly("usable", &SlabPlan::usable)
      .def_readonly("warnings", &SlabPlan::warnings)
      .def(py::pickle(&planState, &planFromState));
  m.def(
      "check_options", [](const py::dict& options) { toParameters(options); }, py::arg("options"));
  m.def("plan_slabs", &planSlabs, py::arg("paths"), py::arg("slab_points"));
  m.def("mesh_slab", &meshSlab, py::arg("plan"), py::arg("slab"), py::arg("options"));
  m.def("stitch_seam", &stitchSeam, py::arg("plan"), py::arg("seam"), py::arg("left"),
        py::arg("right"), py::arg("options"));
  py::class_<Stream>(m, "FaceStream")
      .def(py::init<const std::string&>(), py::arg("output"))
      .def("add", &Stream::add, py::arg("faces"))
      .def_property_readonly("count", &Stream::count)
      .def("finish", &Stream::finish, py::arg("paths"), py::arg("comment"));
}

} // namespace pcl_ipd_py
