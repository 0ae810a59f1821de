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

// Faces of point ids back from numpy, checked as the engine's own calls check them.
std::vector<Tri> toTris(const py::handle& obj, const char* what, std::int64_t points) {
  std::vector<Tri> out;
  for (const auto& t : toFaces(obj, what, points))
    out.push_back({static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
                   static_cast<std::uint32_t>(t[2])});
  return out;
}

Rim toRim(const py::handle& rim, std::int64_t points) {
  py::tuple t;
  try {
    t = py::cast<py::tuple>(rim);
  } catch (const py::cast_error&) {
    throw py::type_error("a rim is a tuple (faces, finished)");
  }
  if (t.size() != 2) throw py::value_error("a rim is (faces, finished)");
  Rim out;
  out.triangles = toTris(t[0], "rim", points);
  for (const int v : toIndices(t[1], "rim finished", points))
    out.finished.push_back(static_cast<std::uint32_t>(v));
  return out;
}

py::tuple fromRim(Rim&& rim) {
  const auto n = static_cast<py::ssize_t>(rim.finished.size());
  return py::make_tuple(faces(std::move(rim.triangles)),
                        handOver<std::uint32_t>(std::move(rim.finished), {n}));
}

// Pickled plans say what made them: workers of another build would draw other bands. Raise it
// whenever a plan's or a task's rule changes (slab_tasks.cpp's constants among them).
constexpr int kPlanVersion = 1;

py::tuple planState(const SlabPlan& p) {
  std::vector<std::pair<double, double>> seams;
  for (const auto& s : p.seams) seams.emplace_back(s.cut, s.spacing);
  return py::make_tuple(kPlanVersion, pcl_ipd_cli::Seam{0, 1}.halfWidth(), p.paths, p.axis, seams,
                        p.slab_points, p.chunk_range, p.points, p.usable, p.warnings,
                        py::make_tuple(p.centroid.x(), p.centroid.y(), p.centroid.z()));
}

SlabPlan planFromState(const py::tuple& t) {
  if (t.size() != 11 || !py::isinstance<py::int_>(t[0]) || t[0].cast<int>() != kPlanVersion ||
      !py::isinstance<py::float_>(t[1]) ||
      t[1].cast<double>() != pcl_ipd_cli::Seam{0, 1}.halfWidth())
    throw py::value_error("a SlabPlan pickled by another version of pcl_ipd");
  SlabPlan p;
  try {
    p.paths = t[2].cast<std::vector<std::string>>();
    p.axis = t[3].cast<int>();
    for (const auto& [cut, spacing] : t[4].cast<std::vector<std::pair<double, double>>>())
      p.seams.push_back({cut, spacing});
    p.slab_points = t[5].cast<std::vector<std::uint64_t>>();
    p.chunk_range = t[6].cast<std::vector<std::pair<double, double>>>();
    p.points = t[7].cast<std::uint64_t>();
    p.usable = t[8].cast<std::uint64_t>();
    p.warnings = t[9].cast<std::vector<std::string>>();
    const auto c = t[10].cast<std::tuple<double, double, double>>();
    p.centroid = Eigen::Vector3d(std::get<0>(c), std::get<1>(c), std::get<2>(c));
  } catch (const py::cast_error&) {
    throw py::value_error("not a SlabPlan");
  }
  if (p.axis < 0 || p.axis > 2 || p.slab_points.size() != p.seams.size() + 1 ||
      p.chunk_range.size() != (p.points + pcl_ipd_cli::kPointChunk - 1) / pcl_ipd_cli::kPointChunk)
    throw py::value_error("not a SlabPlan");
  return p;
}

SlabPlan planSlabs(const std::vector<std::string>& paths, std::uint64_t slab_points) {
  SlabPlan plan;
  std::string problem;
  {
    py::gil_scoped_release nogil;
    problem = pcl_ipd_cli::planSlabs(paths, slab_points, plan);
  }
  if (!problem.empty()) raiseProblem(problem);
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
  if (!problem.empty()) raiseProblem(problem);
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
  const auto points = static_cast<std::int64_t>(plan.points);
  const Rim l = toRim(left, points), r = toRim(right, points);
  pcl_ipd_cli::SeamMesh out;
  std::string problem;
  {
    py::gil_scoped_release nogil;
    problem = pcl_ipd_cli::stitchSeam(plan, j, l, r, params, {}, out);
  }
  if (!problem.empty()) raiseProblem(problem);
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
  Stream(const std::string& output, std::uint64_t points) : stream_(output), points_(points) {
    if (std::string e = stream_.open(); !e.empty()) raiseProblem(e);
  }
  void add(const py::object& tris) {
    const std::vector<Tri> t = toTris(tris, "faces", static_cast<std::int64_t>(points_));
    for (const Tri& x : t)
      if (!stream_.add(x)) raiseProblem("cannot write '" + stream_.scratch() + "' (disk full?)");
  }
  void abort() { stream_.abort(); }
  std::uint64_t count() const { return stream_.count(); }
  void finish(const std::vector<std::string>& paths, const std::string& comment) {
    pcl_ipd_cli::PointSource source;
    std::string e = pcl_ipd_cli::openPointSource(paths, source);
    if (e.empty() && source.count != points_) e = "the input has changed since it was planned";
    if (e.empty()) {
      py::gil_scoped_release nogil;
      e = stream_.finish(source, comment);
    }
    if (!e.empty()) raiseProblem(e);
  }

private:
  pcl_ipd_cli::FaceStream stream_;
  std::uint64_t points_;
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
      .def(py::init<const std::string&, std::uint64_t>(), py::arg("output"), py::arg("points"))
      .def("add", &Stream::add, py::arg("faces"))
      .def("abort", &Stream::abort)
      .def_property_readonly("count", &Stream::count)
      .def("finish", &Stream::finish, py::arg("paths"), py::arg("comment"));
}

} // namespace pcl_ipd_py
