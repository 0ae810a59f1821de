#pragma once
// What the two halves of _pcl_ipd share: module.cpp (the engine's calls) and slabs.cpp (the
// slab and seam tasks pcl_ipd.distributed runs on a cluster).
#include <pcl_ipd/engine/types.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_py {

namespace py = pybind11;

/// Keyword options into Parameters; unknown names are an error, so that a typo is not ignored,
/// and a value of the wrong type is a TypeError naming the option.
pcl_ipd::Parameters toParameters(const py::dict& options);

/// Hands a vector's buffer to numpy: the array owns the vector through a capsule.
template <class T, class V> py::array handOver(V&& v, std::vector<py::ssize_t> shape) {
  auto* owned = new V(std::move(v));
  py::capsule free(owned, [](void* p) { delete static_cast<V*>(p); });
  return py::array_t<T>(shape, reinterpret_cast<const T*>(owned->data()), free);
}

/// An (M, 3) integer array of faces, each index below `points`; ValueError naming `what` else.
std::vector<std::array<int, 3>> toFaces(const py::handle& obj, const char* what,
                                        std::int64_t points);
/// A 1-d integer array of point indices below `points`.
std::vector<int> toIndices(const py::handle& obj, const char* what, std::int64_t points);

/// The library's message as the Python exception for it: MemoryError when out of memory,
/// OSError for a file that cannot be read or written, ValueError for the rest.
[[noreturn]] void raiseProblem(const std::string& message);

/// The slab tasks' functions and classes.
void bindSlabs(py::module_& m);

} // namespace pcl_ipd_py
