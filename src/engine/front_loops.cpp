// Loops of the front (docs/algorithm.md §5): whether two front vertices lie on one loop, and
// whether a triangle joining two loops of one component is a handle the surface has.
#include "engine/grower.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pcl_ipd {
namespace detail {

bool Grower::sameLoop(int a, int b) const {
  // Bounded by the vertex count so that a broken invariant cannot hang the growth.
  const int n = mesh_.vertexCount();
  for (int x = mesh_.frontOut(a), y = mesh_.frontOut(b), steps = 0; steps < n; ++steps) {
    if (x == b || y == a) return true;
    if (x == a || y == b || x < 0 || y < 0) return false; // one loop walked round alone
    x = mesh_.frontOut(x);
    y = mesh_.frontOut(y);
  }
  return false;
}

bool Grower::loopShorterThan(int v, int edges) const {
  int count = 1;
  for (int x = mesh_.frontOut(v); x != v && x >= 0; x = mesh_.frontOut(x))
    if (++count >= edges) return false;
  return true;
}

bool Grower::joinsTwoLoops(int i, int g) const {
  const int a = partRoot(i), b = partRoot(g);
  return a >= 0 && a == b && !sameLoop(i, g);
}

// While anything else can still grow, two loops of one component that meet are nearly always a
// hole left behind and the passing front: joining them turns the hole into a handle. So
// handles wait for the tunnel pass, when the growth has stopped everywhere; the loops a real
// tunnel leaves then face each other across it, and both run round its cross-section, while
// what a sphere leaves are short holes.
// The rims of a strip that growth could not cross from either side (where a scan meets the
// mesh it was added to: docs/algorithm.md §7) join as well, whatever
// their shape: the strip is the handle the surface has.
// Only where a mesh was given: in a run from seeds, side-by-side loops are as often two holes
// along a ridge of a scan (two spurious handles on the bundled LiDAR sweep).
bool Grower::tunnelAllowed(int i, int g) const {
  return tunnel_pass_ && !loopShorterThan(i, params_.min_tunnel_edges) &&
         !loopShorterThan(g, params_.min_tunnel_edges) &&
         ((roundTunnel(i) && roundTunnel(g)) || (mesh_.fixedTriangles() > 0 && stripBetween(i, g)));
}

std::vector<int> Grower::loopFrom(int v) const {
  std::vector<int> loop;
  for (int x = v; x >= 0 && static_cast<int>(loop.size()) < kMaxLoopWalk;) {
    loop.push_back(x);
    x = mesh_.frontOut(x);
    if (x == v) break;
  }
  return loop;
}

bool Grower::stripBetween(int a, int b) const {
  std::vector<int> la = loopFrom(a), lb = loopFrom(b);
  if (la.size() > lb.size()) std::swap(la, lb); // la: the shorter
  if (static_cast<int>(la.size()) < kStripEdges * params_.min_tunnel_edges) return false;
  const auto frontNormal = [&](int x) -> const Eigen::Vector3d& {
    return mesh_.normal(mesh_.frontTriangle(mesh_.findEdge(x, mesh_.frontOut(x))));
  };
  double length = 0;
  for (const auto* loop : {&la, &lb})
    for (const int x : *loop) length += (pos_[mesh_.frontOut(x)] - pos_[x]).norm();
  const double reach = kStripReach * length / static_cast<double>(la.size() + lb.size());
  if (!(reach > 0)) return false;
  // The longer loop's vertices hashed in cells of the reach: each query looks at 27 cells.
  // Clamped before the cast (a far outlier's cell would overflow), hashed unsigned: equal keys
  // of distinct cells only cost a distance test.
  const auto cell = [&](const Eigen::Vector3d& p, int axis) {
    return static_cast<std::int64_t>(std::clamp(std::floor(p[axis] / reach), -1e15, 1e15));
  };
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::int64_t>((static_cast<std::uint64_t>(x) * 73856093u) ^
                                     (static_cast<std::uint64_t>(y) * 19349663u) ^
                                     (static_cast<std::uint64_t>(z) * 83492791u));
  };
  std::vector<std::pair<std::int64_t, int>> cells;
  cells.reserve(lb.size());
  for (const int x : lb)
    cells.emplace_back(key(cell(pos_[x], 0), cell(pos_[x], 1), cell(pos_[x], 2)), x);
  std::sort(cells.begin(), cells.end());
  std::size_t near = 0;
  for (const int x : la) {
    bool found = false;
    const std::int64_t cx = cell(pos_[x], 0), cy = cell(pos_[x], 1), cz = cell(pos_[x], 2);
    for (int d = 0; d < 27 && !found; ++d) {
      const std::int64_t k = key(cx + d % 3 - 1, cy + d / 3 % 3 - 1, cz + d / 9 - 1);
      for (auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(k, -1));
           it != cells.end() && it->first == k && !found; ++it)
        found = (pos_[it->second] - pos_[x]).squaredNorm() <= reach * reach &&
                frontNormal(it->second).dot(frontNormal(x)) >= kStripFacing;
    }
    near += found;
  }
  return static_cast<double>(near) >= kStripShare * static_cast<double>(la.size());
}

// A hole is a loop round missing surface: the plane that best fits it lies along the surface,
// so the mesh at the loop faces along that plane's normal. A loop round a tunnel lies across
// the surface: the mesh at it faces away from the tunnel's axis, across the plane's normal.
bool Grower::roundTunnel(int v) const {
  const std::vector<int> loop = loopFrom(v);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int x : loop) mean += pos_[x];
  mean /= static_cast<double>(loop.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int x : loop) cov += (pos_[x] - mean) * (pos_[x] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(0);
  double along = 0;
  for (int x : loop)
    along +=
        std::abs(axis.dot(mesh_.normal(mesh_.frontTriangle(mesh_.findEdge(x, mesh_.frontOut(x))))));
  return along < kTunnelFacing * static_cast<double>(loop.size());
}

} // namespace detail
} // namespace pcl_ipd
