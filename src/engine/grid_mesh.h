#pragma once
// Triangles on the cells of a pixel grid: which exist, their fans at each pixel, and the rule
// every triangle of an organized cloud passes (docs/algorithm.md §10).

#include <pcl_ipd/engine/types.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// The test of one triangle of an organized cloud, in the sensor's frame: not along a ray, not
/// too long, not too thin, and not folded over as seen from the sensor. The grid's triangles
/// and the triangles that close its holes both pass it.
class GridTriangleRule {
public:
  /// `lattice_sign` as GridChart::lattice_sign; the points it is given are the sensor-frame
  /// positions divided by `range_scale` (so that no product of coordinates overflows).
  GridTriangleRule(const Parameters& params, int lattice_sign, double range_scale);
  /// p, q, r counter-clockwise in (column, row) order.
  bool admits(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r) const {
    return edgeAdmitted(p, q) && edgeAdmitted(q, r) && edgeAdmitted(r, p) && shapeAdmitted(p, q, r);
  }
  /// The edge part of admits(), for callers that test each edge once.
  bool edgeAdmitted(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const;
  /// The rest of admits(): orientation and smallest angle.
  bool shapeAdmitted(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                     const Eigen::Vector3d& r) const;

private:
  /// A triangle this close to edge-on as seen from the sensor (cos^2 of the angle between its
  /// normal and the ray) is taken for edge-on: rounding could give it either orientation.
  static constexpr double kEdgeOn = 1e-18;

  double range_scale_;
  double cos_view_;
  double jump_;
  std::array<double, 3> max_edge_;
  bool limit_edges_;
  double sin2_min_angle_;
  int sign_;
};

/// The triangles on a width x height grid, at most two per cell of four pixels, split by one of
/// the cell's diagonals. Every triangle's pixels are counter-clockwise in (column, row) order,
/// so the triangles are consistently oriented, and no edge can have more than two.
class GridMesh {
public:
  GridMesh(int width, int height);

  int width() const { return w_; }
  int height() const { return h_; }
  int cells() const { return (w_ - 1) * (h_ - 1); }
  /// Cell (u, v) has pixels (u, v), (u + 1, v), (u, v + 1), (u + 1, v + 1).
  int cellAt(int u, int v) const { return v * (w_ - 1) + u; }

  /// The pixels of triangle `which` (0 or 1) of `cell` split along its a-d diagonal (else b-c).
  std::array<int, 3> corners(int cell, int which) const;
  bool has(int cell, int which) const { return (bits_[cell] >> which) & 1; }
  bool splitAD(int cell) const { return !(bits_[cell] & kSplitBC); }
  /// Both triangles of the cell exist.
  bool full(int cell) const { return (bits_[cell] & 3) == 3; }
  /// Every cell round pixel (x, y) holds both its triangles: its fan is closed.
  bool inside(int x, int y) const {
    return x > 0 && y > 0 && x < w_ - 1 && y < h_ - 1 && full(cellAt(x - 1, y - 1)) &&
           full(cellAt(x, y - 1)) && full(cellAt(x - 1, y)) && full(cellAt(x, y));
  }
  /// Sets a cell's diagonal and which of its two triangles exist.
  void setCell(int cell, bool split_ad, bool first, bool second);
  void drop(int cell, int which) { bits_[cell] &= static_cast<std::uint8_t>(~(1u << which)); }

  /// A triangle at a pixel, as (cell, which) and its other two pixels: `out` follows the pixel
  /// counter-clockwise, `in` precedes it.
  struct Incident {
    int cell, which, out, in;
  };
  /// The triangles at pixel p (at most 8), in a fixed order.
  int incident(int p, std::array<Incident, 8>& list) const;

  /// Fan of each incident triangle (as from incident()); returns the number of fans.
  static int fans(const std::array<Incident, 8>& list, int count, std::array<int, 8>& fan);

  /// Until no pixel has two fans, drops the triangles of all but the largest fan at each.
  /// Returns how many triangles went.
  std::size_t dropPinches();

  std::size_t triangleCount() const;

private:
  static constexpr std::uint8_t kSplitBC = 4;
  int w_, h_;
  std::vector<std::uint8_t> bits_;
};

/// The cells' triangles of `q` (sensor frame; only where `on_grid`): in each cell the diagonal
/// that keeps the more triangles admitted, the shorter of the two on a tie. Rows [row_begin,
/// row_end) of cells.
void makeCells(const std::vector<Eigen::Vector3d>& q, const std::vector<char>& on_grid,
               const GridTriangleRule& rule, int row_begin, int row_end, GridMesh& mesh);

} // namespace detail
} // namespace pcl_ipd
