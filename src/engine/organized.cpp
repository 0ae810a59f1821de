// An organized cloud meshed on its pixel grid (docs/algorithm.md §10): the camera model, the
// cells' triangles, pinches dropped, small holes closed, and the result in the engine's terms.
#include <pcl_ipd/engine/organized.h>

#include "engine/grid_chart.h"
#include "engine/grid_holes.h"
#include "engine/grid_mesh.h"
#include "engine/mesh_state.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <new>
#include <string>

namespace pcl_ipd {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// More off-grid points than this and the cloud is not taken for an image.
constexpr double kMaxOffGrid = 0.02;
// Rows of cells between two progress reports.
// Each chunk is one parallel region: few of them, since on a loaded machine every region waits
// for its slowest thread.
constexpr int kRowChunk = 128;

bool report(const EngineCallbacks& cb, std::size_t done, std::size_t total) {
  if (!cb.progress) return true;
  Progress p;
  p.stage = "grid";
  p.done = done;
  p.total = total;
  return cb.progress(p);
}

// States and components of the finished mesh, in the engine's terms.
void describe(const std::vector<char>& used, const std::vector<char>& usable, Result& r) {
  const int n = static_cast<int>(usable.size());
  for (int p = 0; p < n; ++p)
    if (usable[p]) r.states[p] = used[p] ? PointState::Fixed : PointState::Free;
  for (const auto& loop : r.boundary_loops)
    for (const int p : loop) r.states[p] = PointState::Boundary;
  r.components = detail::labelComponents(r.triangles, n, r.part_ids);
}

// The median edge of a sample of the triangles, for Result::mean_spacing.
double medianEdge(const std::vector<std::array<int, 3>>& tris,
                  const std::vector<Eigen::Vector3d>& q) {
  std::vector<double> e;
  const std::size_t step = std::max<std::size_t>(1, tris.size() / 4096);
  for (std::size_t t = 0; t < tris.size(); t += step)
    e.push_back((q[tris[t][0]] - q[tris[t][1]]).norm());
  if (e.empty()) return 0;
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
  return e[e.size() / 2];
}

Result run(const GridInput& in, const Parameters& params, const EngineCallbacks& cb) {
  Result r;
  r.method = "grid";
  const int w = in.width, h = in.height;
  if (w <= 0 || h <= 0 ||
      in.points.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    r.message = "an organized cloud needs width x height points";
    return r;
  }
  if (static_cast<std::size_t>(w) * static_cast<std::size_t>(h) >
      static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    r.message = "the image has more pixels than the engine's indices can hold";
    return r;
  }
  if (const std::string bad = validateParameters(params); !bad.empty()) {
    r.message = bad;
    return r;
  }
  const Eigen::Vector4d pose_q = in.sensor_orientation.coeffs();
  const double q_scale = pose_q.cwiseAbs().maxCoeff();
  if (!in.sensor_origin.allFinite() || !pose_q.allFinite() || !(q_scale > 0)) {
    r.message = "the sensor pose must be a finite origin and a finite non-zero quaternion";
    return r;
  }
  const int n = w * h;
  r.states.assign(n, PointState::None);
  r.part_ids.assign(n, -1);

  auto t0 = Clock::now();
  // The sensor's frame: its rays start at the origin.
  // Scaled before normalising, so that a tiny quaternion does not underflow to zero.
  const Eigen::Matrix3d to_sensor =
      Eigen::Quaterniond(pose_q / q_scale).normalized().toRotationMatrix().transpose();
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<Eigen::Vector3d> q(n, nan);
  std::vector<char> usable(n, 0);
  std::size_t total = 0;
  // In units of the farthest point, so that the rule's products of coordinates cannot overflow.
  double range_scale = 0;
  for (int p = 0; p < n; ++p) {
    if (!usablePosition(in.points[p])) continue;
    const Eigen::Vector3d s = to_sensor * (in.points[p] - in.sensor_origin);
    if (!s.allFinite()) continue;
    q[p] = s;
    usable[p] = 1;
    r.states[p] = PointState::Free;
    range_scale = std::max(range_scale, s.cwiseAbs().maxCoeff());
    ++total;
  }
  if (range_scale > 0)
    for (int p = 0; p < n; ++p)
      if (usable[p]) q[p] /= range_scale;
  if (total < 3) {
    r.message = "fewer than three finite points";
    return r;
  }
  if (!report(cb, 0, static_cast<std::size_t>(n))) {
    r.cancelled = true;
    r.message = "cancelled";
    return r;
  }
  detail::GridChart chart;
  if (!detail::fitChart(q, w, h, kMaxOffGrid, chart, r.message)) return r;
  r.projection = chart.projection;
  r.off_grid = chart.off_grid;
  r.times.preparation = since(t0);

  t0 = Clock::now();
  const detail::GridTriangleRule rule(params, chart.lattice_sign, range_scale);
  detail::GridMesh mesh(w, h);
  for (int row = 0; row + 1 < h; row += kRowChunk) {
    const int end = std::min(h - 1, row + kRowChunk);
    detail::makeCells(q, chart.on_grid, rule, row, end, mesh);
    // A cancel keeps the rows made: the repair below still makes them a valid mesh.
    if (!report(cb, static_cast<std::size_t>(end + 1) * w, static_cast<std::size_t>(n))) {
      r.cancelled = true;
      r.message = "cancelled after " + std::to_string(end) + " of " + std::to_string(h - 1) +
                  " rows of cells";
      break;
    }
  }
  mesh.dropPinches();
  r.times.growth = since(t0);

  t0 = Clock::now();
  std::vector<char> used;
  r.boundary_loops = detail::gridLoops(mesh, used);
  std::vector<std::array<int, 3>> closed;
  const std::size_t open_loops = r.boundary_loops.size();
  if (!r.cancelled)
    closed =
        detail::closeGridHoles(q, chart, rule, mesh, used, params.max_hole_edges, r.boundary_loops);
  r.times.holes = since(t0);

  t0 = Clock::now();
  // Out of the (column, row) orientation into the one facing the sensor: det(p, q, r) < 0.
  const bool flip = chart.lattice_sign > 0;
  r.triangles.reserve(mesh.triangleCount() + closed.size());
  for (int cell = 0; cell < mesh.cells(); ++cell)
    for (int which = 0; which < 2; ++which)
      if (mesh.has(cell, which)) r.triangles.push_back(mesh.corners(cell, which));
  r.triangles.insert(r.triangles.end(), closed.begin(), closed.end());
  r.holes_filled = open_loops - r.boundary_loops.size();
  if (flip) {
    for (auto& t : r.triangles) std::swap(t[1], t[2]);
    for (auto& loop : r.boundary_loops) std::reverse(loop.begin() + 1, loop.end());
  }
  describe(used, usable, r);
  r.mean_spacing = medianEdge(r.triangles, q) * range_scale;
  if (cb.observer) {
    for (const auto& t : r.triangles) cb.observer->triangle(t, -1, -1);
    for (int c = 0; c < r.components; ++c) cb.observer->componentDone(c);
  }
  if (r.off_grid > 0)
    r.warnings.push_back(std::to_string(r.off_grid) + " points lie too far from their pixel's " +
                         "ray to be meshed on the grid and were left out");
  r.ok = !r.triangles.empty();
  if (!r.ok && r.message.empty())
    r.message = "no triangle of the grid passes the view-angle, edge-length and shape tests";
  r.times.output = since(t0);
  return r;
}

} // namespace

Result triangulateGrid(const GridInput& input, const Parameters& params,
                       const EngineCallbacks& callbacks) {
  try {
    return run(input, params, callbacks);
  } catch (const std::bad_alloc&) {
    Result r;
    r.method = "grid";
    r.message = "out of memory";
    return r;
  }
}

} // namespace pcl_ipd
