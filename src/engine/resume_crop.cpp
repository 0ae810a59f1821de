#include "engine/resume_crop.h"

#include "engine/mesh_state.h"

#include <pcl_ipd/engine/types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace pcl_ipd {
namespace detail {
namespace {

/// Cells of the crop's grid, in median mesh edges: points this far from a point that can change
/// keep whole neighbour lists (k = 30 reaches about 3 edges, k = 50 about 4), and whatever
/// growth makes there has room.
constexpr double kCellEdges = 6;
/// No crop unless it leaves out at least this share of the cloud.
constexpr double kMaxCropShare = 0.7;

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

} // namespace

std::vector<char> closedRound(std::size_t n, const std::vector<std::array<int, 3>>& mesh) {
  // Round a closed fan every second vertex of a triangle (v, a, b) is the third of another:
  // the sums of their hashes agree. At a boundary vertex the ends of the fan differ.
  std::vector<std::uint64_t> balance(n, 0);
  std::vector<char> closed(n, 0);
  for (const auto& t : mesh)
    for (int s = 0; s < 3; ++s) {
      const int v = t[s];
      if (v < 0 || static_cast<std::size_t>(v) >= n) continue;
      closed[v] = 1;
      balance[v] += mix(static_cast<std::uint64_t>(t[(s + 1) % 3])) -
                    mix(static_cast<std::uint64_t>(t[(s + 2) % 3]));
    }
  for (std::size_t v = 0; v < n; ++v)
    if (balance[v] != 0) closed[v] = 0;
  return closed;
}

bool cropForResume(const std::vector<Eigen::Vector3d>& points,
                   const std::vector<std::array<int, 3>>& mesh, const std::vector<char>& closed,
                   std::size_t min_points, ResumeCrop& crop) {
  const std::size_t n = points.size();
  crop = ResumeCrop();
  for (const auto& t : mesh)
    for (const int v : t)
      if (!usablePosition(points[v])) return false; // for the whole run to refuse
  // What can change: points the mesh does not use, and its open vertices.
  std::vector<int> active;
  for (std::size_t p = 0; p < n; ++p)
    if (usablePosition(points[p]) && !closed[p]) active.push_back(static_cast<int>(p));
  if (active.empty() || static_cast<double>(active.size()) > 0.5 * static_cast<double>(n) ||
      mesh.empty())
    return false;

  std::vector<double> edges;
  for (std::size_t t = 0; t < mesh.size(); t += 16)
    edges.push_back((points[mesh[t][0]] - points[mesh[t][1]]).norm());
  std::nth_element(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(edges.size() / 2),
                   edges.end());
  // Every new triangle has its vertices among the open points and within reach of their lists:
  // the triangles left out must lie farther away than any edge reaches.
  const double longest = *std::max_element(edges.begin(), edges.end());
  const double cell = std::max(kCellEdges * edges[edges.size() / 2], 2 * longest);
  if (!(cell > 0) || !std::isfinite(cell)) return false;
  const Eigen::Vector3d origin = points[mesh[0][0]];
  const auto key = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const Eigen::Vector3d q = (p - origin) / cell;
    // Far cells may share a key: that only adds points to the crop.
    const auto c = [](double x, int d) {
      const double f = std::floor(std::clamp(x, -1e15, 1e15));
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(f) + d) & 0x1fffff;
    };
    return c(q.x(), dx) << 42 | c(q.y(), dy) << 21 | c(q.z(), dz);
  };
  std::unordered_set<std::uint64_t> seeds, region;
  for (const int p : active) seeds.insert(key(points[p], 0, 0, 0));
  for (const int p : active) {
    if (!seeds.erase(key(points[p], 0, 0, 0))) continue; // its cell is done
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) region.insert(key(points[p], dx, dy, dz));
  }
  std::vector<char> in(n, 0);
  for (std::size_t p = 0; p < n; ++p)
    in[p] = usablePosition(points[p]) && region.count(key(points[p], 0, 0, 0)) > 0;
  // The triangles with a vertex in the region, and their vertices; the vertices that also have
  // a triangle left out are finished.
  std::vector<char> outside(n, 0);
  for (std::size_t t = 0; t < mesh.size(); ++t) {
    const auto& tri = mesh[t];
    if (in[tri[0]] || in[tri[1]] || in[tri[2]])
      crop.triangles.push_back(static_cast<int>(t));
    else
      for (const int v : tri) outside[v] = 1;
  }
  for (const int t : crop.triangles)
    for (const int v : mesh[t]) in[v] = 1;
  for (std::size_t p = 0; p < n; ++p)
    if (in[p]) {
      if (outside[p]) crop.finished.push_back(static_cast<int>(crop.points.size()));
      crop.points.push_back(static_cast<int>(p));
    }
  if (crop.points.size() < min_points ||
      static_cast<double>(crop.points.size()) > kMaxCropShare * static_cast<double>(n))
    return false;
  // Growth tells a handle from a join by the components it sees: where the crop cuts a
  // component of the mesh in two and the two parts lie close (two faces of a plate), it could
  // make a handle as a join. Parts that far apart no triangle could join, and parts without an
  // open vertex (slivers of mesh in a corner of the region) cannot grow at all.
  std::vector<int> whole, part;
  labelComponents(mesh, static_cast<int>(n), whole);
  std::vector<std::array<int, 3>> cropped;
  cropped.reserve(crop.triangles.size());
  for (const int t : crop.triangles) cropped.push_back(mesh[t]);
  const int parts = labelComponents(cropped, static_cast<int>(n), part);
  std::vector<char> growing(static_cast<std::size_t>(parts), 0);
  for (const auto& t : cropped)
    for (const int v : t)
      if (!closed[v]) growing[part[v]] = 1;
  std::unordered_map<std::uint64_t, std::pair<int, int>> first_in_cell; // (part, whole)
  for (const auto& t : cropped)
    for (const int v : t)
      if (growing[part[v]])
        first_in_cell.emplace(key(points[v], 0, 0, 0), std::make_pair(part[v], whole[v]));
  for (const auto& t : cropped)
    for (const int v : t)
      for (int dx = -1; dx <= 1 && growing[part[v]]; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = first_in_cell.find(key(points[v], dx, dy, dz));
            if (it != first_in_cell.end() && it->second.second == whole[v] &&
                it->second.first != part[v])
              return false;
          }
  return true;
}

} // namespace detail
} // namespace pcl_ipd
