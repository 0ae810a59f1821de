#pragma once
// Energies of the paper: E0 for the seed triangle (§III.A) and E' for candidates (eq. 8).

#include <pcl_ipd/engine/types.h>

#include <Eigen/Core>

namespace pcl_ipd {
namespace detail {

/// E0 = (L_PQ^2 + L_PR^2 + L_QR^2) (L_PR^2 + L_QR^2 - L_PQ^2) / A_PQR: max angle at R, min
/// length. Positive for every non-degenerate R because PQ is P's nearest pair (its side PR is at
/// least as long, so the angle at R is acute).
double seedEnergy(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r);

/// E' of candidate g for edge (i,j), eq. (8); `HalfAngle` replaces cot(angle at g) by
/// cot(angle/2), which stays positive and keeps "minimum length" for obtuse candidates.
double candidateEnergy(const Eigen::Vector3d& pi, const Eigen::Vector3d& pj,
                       const Eigen::Vector3d& pg, EnergyMode mode);

/// What an edge ranks candidate g by, from one cross product: the hot loop of the growth.
struct CandidateMeasure {
  double energy;          ///< candidateEnergy()
  double sin_min_angle;   ///< sinMinAngle()
  Eigen::Vector3d normal; ///< unit normal of (pi, pj, pg); zero when degenerate
};
CandidateMeasure measureCandidate(const Eigen::Vector3d& pi, const Eigen::Vector3d& pj,
                                  const Eigen::Vector3d& pg, EnergyMode mode);

/// Sine of the smallest angle of triangle abc (0 for a degenerate one).
double sinMinAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

} // namespace detail
} // namespace pcl_ipd
