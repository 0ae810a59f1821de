#pragma once
// The open influence region of an active edge (paper §III.B, eqs. 1-4).

#include "engine/mesh_state.h"

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace pcl_ipd {
namespace detail {

/// F1 through the edge and F2/F3 through its ends, each a plane with a normal pointing into the
/// region. F2 and F3 are inclusive. F1 is strict, and generalised from a half-space to a wedge:
/// a candidate may lie below the plane of the old triangle as long as the new triangle turns by
/// less than the maximum fold (cos_fold = 0 is the paper's half-space). This is what lets the
/// front cross a 90-degree crease that it reaches exactly along its edge.
struct InfluenceRegion {
  Eigen::Vector3d pi, pj;
  Eigen::Vector3d nij; ///< unit normal of the old triangle
  Eigen::Vector3d n1, n2, n3;
  double cos_fold = 0;
  double eps = 1e-9; ///< in normalised units (median spacing = 1)

  bool contains(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - pi;
    if (!(n2.dot(d) >= -eps && n3.dot(x - pj) >= -eps)) return false;
    // F1 as a wedge: ahead - cos_fold * |(ahead, up)| > eps, decided without a square root
    // because this runs for every neighbour of every edge.
    const double ahead = n1.dot(d), up = nij.dot(d);
    const double r2 = ahead * ahead + up * up;
    const double need = ahead - eps; // must exceed cos_fold * r
    if (cos_fold >= 0) return need > 0 && need * need > cos_fold * cos_fold * r2;
    return need > 0 || cos_fold * cos_fold * r2 > need * need;
  }
};

/// Region of the front edge i->j whose existing triangle has unit outward normal `nij`, with the
/// F2'/F3' renewal (eq. 4 and its mirror) when other edges at i or j lie inside F2 or F3.
InfluenceRegion buildRegion(const MeshState& mesh, const std::vector<Eigen::Vector3d>& pos, int i,
                            int j, const Eigen::Vector3d& nij, double theta, double cos_fold);

} // namespace detail
} // namespace pcl_ipd
