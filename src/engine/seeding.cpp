// Seed triangles (paper §III.A): the topmost free point that can seed along its plane, its
// nearest neighbour, the R of least E0, and the orientation of every further component.
#include "engine/grower.h"

#include "engine/energy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace pcl_ipd {
namespace detail {

// Two rounds down the height order: first only seeds that lie along the plane of their first
// point's neighbourhood (planeNormal), then any; once the first round has passed every point,
// the second takes what is left and the first never returns. The topmost point of a noisy
// surface is its highest spike: its list may fit no plane, or its nearest neighbour lie below
// it, and a seed standing steeply across the surface has nothing to tell its way out by.
// Within a round the cursor only moves on, so a point that fails is not tried again in it.
// A scan's seeds seen edge-on come in a third round, and only while nothing has grown: a scan
// that sees its surface only at grazing angles still gets a mesh.
bool Grower::findSeed(Triangle& seed) {
  for (; seed_round_ < 3; ++seed_round_, seed_cursor_ = 0) {
    if (seed_round_ == 2 && (!cloud_.hasSensors() || !mesh_.triangles().empty())) break;
    for (; seed_cursor_ < seed_order_.size() && !cancelled_; ++seed_cursor_) {
      if (++work_ % kReportEvery == 0 && !reportProgress("growth")) return false;
      const int p = seed_order_[seed_cursor_];
      // Unusable: points dropped after the order was made (on a given mesh, §7).
      if (!cloud_.usable[p] || mesh_.kind(p) != VertexKind::Free) continue;
      if (seedTriangleFor(p, seed, seed_round_ == 0, seed_round_ == 2)) return true;
    }
  }
  return false;
}

bool Grower::seedTriangleFor(int p, Triangle& seed, bool along_plane, bool edge_on) {
  const int* nb = cloud_.neighbours(p);
  const int count = cloud_.neighbourCount(p);
  // A point whose neighbourhood is mostly meshed is a leftover of a grown component, not the
  // top of a new one.
  int free_count = 0, q = -1;
  for (int e = 0; e < count; ++e)
    if (mesh_.kind(nb[e]) == VertexKind::Free) {
      ++free_count;
      if (q == -1) q = nb[e];
    }
  if (q == -1 || 2 * free_count < count) return false;
  // In findSeed's first round the seed also keeps within the surface deviation of P's plane,
  // which a noise spike without a surface normal is not held to otherwise.
  const Eigen::Vector3d plane = along_plane ? planeNormal(p) : Eigen::Vector3d::Zero();
  if (along_plane && plane.squaredNorm() == 0) return false;

  // Paper §III.A step 3: R from kNN(P) and kNN(Q) minimising E0.
  nextMark();
  candidates_.clear();
  const auto consider = [&](int r) {
    if (r == p || r == q || mark_[r] == mark_now_) return;
    mark_[r] = mark_now_;
    if (mesh_.kind(r) != VertexKind::Free || !wellShaped(p, q, r)) return;
    candidates_.push_back({seedEnergy(pos_[p], pos_[q], pos_[r]), r});
  };
  for (int e = 0; e < count; ++e) consider(nb[e]);
  const int* nq = cloud_.neighbours(q);
  for (int e = 0; e < cloud_.neighbourCount(q); ++e) consider(nq[e]);
  std::sort(candidates_.begin(), candidates_.end());
  // The seed obeys the rule every triangle obeys (docs/algorithm.md §4).
  for (const Candidate& c : candidates_) {
    const Eigen::Vector3d n = triangleNormal(p, q, c.index);
    if (along_plane && !alongPlane(n, plane)) continue;
    // A scan's seed is judged the way it will face: towards its sensors (orientSeed()). One
    // seen edge-on is a sliver across a scan line, not a piece of surface (§6).
    int a = q, b = c.index;
    double facing = 0;
    if (cloud_.hasSensors() && cloud_.sensorCosine(p, a, b, facing)) {
      if (!edge_on && std::abs(facing) < kEdgeOnSeed) continue;
      if (facing < 0) std::swap(a, b);
    }
    if (!admissible(p, a, b)) continue;
    seed = {p, a, b};
    orientSeed(seed);
    return true;
  }
  return false;
}

// How strongly the mesh triangles near the seed agree with its winding (positive) or disagree.
// Across a bend between two consistently oriented triangles, each centre lies on the far side
// of the other's tangent plane for a convex bend and on the near side for a concave one, so
// (n_t . d)(n_s . d) < 0 whatever the bend; on gentle bends the normals also simply agree.
// The triangles are those within the seed's reach in space, not only those on its neighbours:
// the neighbours of a point on one of two close sheets lie on its own sheet (§1), and the other
// sheet, meshed already, is what tells the way out.
double Grower::meshVote(const Triangle& seed, const Eigen::Vector3d& n) {
  const Eigen::Vector3d c = (pos_[seed[0]] + pos_[seed[1]] + pos_[seed[2]]) / 3.0;
  double reach2 = 0;
  for (int v : seed) reach2 = std::max(reach2, cloud_.reach2[v]);
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(std::sqrt(reach2));
  grid_.query(c - half, c + half, nearby_);
  // Summed in id order, so that the vote does not follow the grid's layout.
  std::sort(nearby_.begin(), nearby_.end());
  double vote = 0;
  for (const int t : nearby_) {
    if (!mesh_.alive(t)) continue;
    const Triangle& tri = mesh_.triangles()[t];
    const Eigen::Vector3d d = c - (pos_[tri[0]] + pos_[tri[1]] + pos_[tri[2]]) / 3.0;
    const double len2 = d.squaredNorm();
    if (!(len2 > 0) || len2 > reach2) continue;
    const double len = std::sqrt(len2);
    const Eigen::Vector3d& nt = mesh_.normal(t);
    const double bend = -(nt.dot(d) / len) * (n.dot(d) / len);
    vote += (nt.dot(n) + 2.0 * bend) / len;
  }
  return vote;
}

// Paper §III.A step 4: outward means along +z at the topmost point (here the topmost that can
// seed along its plane). That holds for the first seed only; later seeds follow the input normals,
// else the mesh already grown next to them, else the paper's rule, and a near-vertical seed far
// from everything points away from the centroid. A scan's seeds face their sensors before all.
void Grower::orientSeed(Triangle& seed) {
  const Eigen::Vector3d n = triangleNormal(seed[0], seed[1], seed[2]);
  double vote = 0;
  // A scan's surface faces the sensor that saw it (docs/algorithm.md §6), whatever else says.
  if (cloud_.hasSensors()) cloud_.sensorCosine(seed[0], seed[1], seed[2], vote);
  if (vote == 0 && params_.use_input_normals && !cloud_.normals.empty()) {
    const Eigen::Vector3d s =
        cloud_.normals[seed[0]] + cloud_.normals[seed[1]] + cloud_.normals[seed[2]];
    if (s.norm() > 0.5) vote = s.dot(n);
  }
  if (vote == 0 && !mesh_.triangles().empty()) vote = meshVote(seed, n);
  if (vote == 0) {
    // The plane of P's neighbourhood, turned to the seed's side, speaks for the surface better
    // than the seed's own normal, which noise tilts (measured on the bundled LiDAR sweeps: 66
    // and 87 components, against 69 and 89 by the seed's normal).
    Eigen::Vector3d m = planeNormal(seed[0]);
    m = alongPlane(n, m) ? Eigen::Vector3d(m.dot(n) < 0 ? -m : m) : n;
    const double up = m.dot(params_.up.normalized());
    if (std::abs(up) >= 0.1)
      vote = up;
    else
      vote = m.dot(pos_[seed[0]] - centroid_);
  }
  if (vote < 0) std::swap(seed[1], seed[2]);
}

} // namespace detail
} // namespace pcl_ipd
