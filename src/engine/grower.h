#pragma once
// The region-growing loop (paper §III): seed triangles, active edges, candidate selection by
// E' and the topological cases the paper leaves implicit (algorithm.md §11.3-11.7).

#include "engine/influence_region.h"
#include "engine/integrity.h"
#include "engine/mesh_state.h"
#include "engine/neighbourhood.h"
#include "engine/triangle_grid.h"

#include <pcl_ipd/engine/triangulate.h>

#include <deque>
#include <utility>
#include <vector>

namespace pcl_ipd {
namespace detail {

class Grower {
public:
  Grower(const PreparedCloud& cloud, const Parameters& params, const EngineCallbacks& callbacks);

  /// Seeds and grows every component, then retries boundary edges. Stops early on cancel.
  void run();

  MeshState& mesh() { return mesh_; }
  const MeshState& mesh() const { return mesh_; }
  IntegrityChecker& integrity() { return integrity_; }
  const std::vector<Eigen::Vector3d>& positions() const { return pos_; }
  const PreparedCloud& cloud() const { return cloud_; }
  /// Adds a triangle whose edges are new or front edges in the right direction.
  void commit(const Triangle& t, int from, int to);
  bool cancelled() const { return cancelled_; }
  /// Removes the triangles around `loop` that can go without pinching a vertex, then grows the
  /// opening again with the usual rules; returns the number of triangles removed.
  std::size_t retractAndRegrow(const std::vector<int>& loop);
  /// Marks every front edge still active (made by hole filling, never processed) a boundary
  /// edge, and tells the observer, so that the events account for every open edge.
  void retireActiveFront();
  /// Gluing front edge s->t to a triangle whose third vertex is x stays within the fold limit.
  bool foldFree(int s, int t, int x) const;
  /// The fans at the vertices of (a,b,c) stay embedded in their tangent planes.
  bool fansStayFlat(int a, int b, int c) const;
  /// Asks the progress callback; false once the user has cancelled.
  bool reportProgress(const char* stage);

private:
  /// Triangles, or processed edges and seed candidates, between two progress reports: small
  /// enough for a responsive cancel, large enough to cost nothing.
  static constexpr std::size_t kReportEvery = 4096;

  struct Candidate {
    double energy;
    int index;
    int tier = 0; ///< 1 when the candidate folds the surface beyond preferred_max_fold
    bool operator<(const Candidate& o) const {
      if (tier != o.tier) return tier < o.tier;
      return energy < o.energy || (energy == o.energy && index < o.index);
    }
  };
  /// An extra triangle (the ear) that resolves the pinch of a front merge (case E).
  struct Ear {
    Triangle tri;
    double energy;
  };

  bool findSeed(Triangle& seed);
  bool seedTriangleFor(int p, Triangle& seed);
  void orientSeed(Triangle& seed) const;
  double meshVote(const Triangle& seed, const Eigen::Vector3d& n) const;
  void drain();
  void retryBoundaries(std::vector<int>& edges);
  void processEdge(int i, int j);
  bool tryCandidate(int i, int j, const Eigen::Vector3d& nij, int g);
  bool earFor(int s, int t, int x, const Eigen::Vector3d& n_st, const IndexedTriangle& pending,
              Ear& ear);
  /// Triangle (a,b,c) lies within max_surface_deviation of its vertices' kNN planes.
  bool alongSurface(int a, int b, int c) const;
  bool wellShaped(int a, int b, int c) const;
  Eigen::Vector3d triangleNormal(int a, int b, int c) const;

  const PreparedCloud& cloud_;
  const std::vector<Eigen::Vector3d>& pos_;
  Parameters params_;
  EngineCallbacks callbacks_;
  double sin_min_angle_;
  double cos_max_deviation_;
  double cos_surface_deviation_;
  double cos_preferred_fold_;

  MeshState mesh_;
  TriangleGrid grid_;
  IntegrityChecker integrity_;
  std::deque<std::pair<int, int>> queue_;
  std::vector<int> boundary_edges_; ///< marked boundary since the last hand-over
  std::vector<int> settled_;        ///< boundary after their own component's retries
  std::vector<std::pair<int, int>> new_front_;

  std::vector<int> seed_order_;
  std::size_t seed_cursor_ = 0;
  std::vector<char> seed_rejected_;
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();

  std::vector<std::uint32_t> mark_;
  std::uint32_t mark_now_ = 0;
  std::vector<Candidate> candidates_;

  int components_ = 0;
  std::size_t used_ = 0;
  std::size_t last_report_ = 0;
  std::size_t work_ = 0; ///< edges processed and seed points examined, for progress reports
  bool cancelled_ = false;
};

} // namespace detail
} // namespace pcl_ipd
