#pragma once
// The open influence region of an active edge (paper §III.B, eqs. 1-4).

#include "engine/mesh_state.h"

#include <Eigen/Core>

#include <vector>

namespace pcl_ipd {
namespace detail {

/// F1 through the edge and F2/F3 through its ends, each a plane with a normal pointing into the
/// region; inside means in front of all three (F1 strictly, so points on the edge's line are out).
struct InfluenceRegion {
  Eigen::Vector3d pi, pj;
  Eigen::Vector3d n1, n2, n3;
  double eps = 1e-9; ///< in normalised units (median spacing = 1)

  bool contains(const Eigen::Vector3d& x) const {
    return n1.dot(x - pi) > eps && n2.dot(x - pi) >= -eps && n3.dot(x - pj) >= -eps;
  }
};

/// Region of the front edge i->j whose existing triangle has unit outward normal `nij`, with the
/// F2'/F3' renewal (eq. 4 and its mirror) when other edges at i or j lie inside F2 or F3.
InfluenceRegion buildRegion(const MeshState& mesh, const std::vector<Eigen::Vector3d>& pos, int i,
                            int j, const Eigen::Vector3d& nij, double theta);

} // namespace detail
} // namespace pcl_ipd
