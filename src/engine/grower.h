#pragma once
// The region-growing loop (paper §III): seed triangles, active edges, candidate selection by
// E' and the topological cases the paper leaves implicit (docs/algorithm.md §3-5).

#include "engine/influence_region.h"
#include "engine/integrity.h"
#include "engine/mesh_state.h"
#include "engine/neighbourhood.h"
#include "engine/triangle_grid.h"

#include <pcl_ipd/engine/triangulate.h>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace pcl_ipd {
namespace detail {

class Grower {
public:
  Grower(const PreparedCloud& cloud, const Parameters& params, const EngineCallbacks& callbacks);

  /// How adopt() treats the triangles it is given.
  struct Adoption {
    /// Which triangles (by their index in `given`) are tested for intersection; empty: each
    /// against those before it, which tests every pair. Otherwise each triangle chosen is
    /// tested against all the others, and the caller vouches for the pairs of others (meshes
    /// this engine made, away from where they meet).
    std::function<bool(int)> tested;
    /// Tell the observer of each triangle (not when it has seen them made already).
    bool announce = true;
    /// Keep the triangles as they are (a caller's mesh); else later steps may take them out
    /// as any other (meshes of blocks, which hole filling may have to open up).
    bool fixed = true;
    /// When given, the ids of all the tested triangles that meet one inserted before them are
    /// put here, instead of stopping at the first.
    std::vector<int>* conflicts = nullptr;
    /// Vertices of `given` that it holds every triangle of (the rest of their fan lies outside
    /// this cloud: a tile already written, docs/algorithm.md §9): no new triangle may use them.
    const std::vector<int>* finished = nullptr;
  };
  /// Loads `given` (indices into the cloud, each counter-clockwise about its outward normal) as
  /// fixed triangles whose front run() grows first: growth resumed from an existing mesh
  /// (docs/algorithm.md §7). Call before run(). Returns false, with the reason in `why` and the
  /// grower unusable, when a triangle uses a point the cloud cannot use or is degenerate, when
  /// the triangles do not form an oriented edge- and vertex-manifold mesh, or when a tested
  /// triangle intersects another.
  bool adopt(const std::vector<Triangle>& given, const Adoption& how, std::string& why);
  /// Seeds and grows every component, then retries boundary edges. Stops early on cancel.
  /// Handles are refused meanwhile (docs/algorithm.md §5).
  void run();
  /// After run() and the closing of small holes: retries every open edge with edges from sheet
  /// to sheet allowed (PreparedCloud::acrossSheets). Returns whether it added anything.
  bool acrossPass();
  /// After that and the closing of small holes: retries every open edge with handles allowed
  /// between long loops. Returns whether it added anything.
  bool tunnelPass();

  MeshState& mesh() { return mesh_; }
  const MeshState& mesh() const { return mesh_; }
  IntegrityChecker& integrity() { return integrity_; }
  const std::vector<Eigen::Vector3d>& positions() const { return pos_; }
  const PreparedCloud& cloud() const { return cloud_; }
  /// Adds a triangle whose edges are new or front edges in the right direction.
  void commit(const Triangle& t, int from, int to);
  /// Takes out triangle t, which must be alive and removable(); its freed edges join the front.
  void remove(int t);
  bool cancelled() const { return cancelled_; }
  /// Marks the run cancelled (the caller's callback said so elsewhere).
  void cancel() { cancelled_ = true; }
  /// Removes the triangles at the vertices of `loop` that can go without pinching a vertex;
  /// returns them in the order they were removed.
  std::vector<Triangle> peelAround(const std::vector<int>& loop);
  /// peelAround(), then grows the opening again with the usual rules; returns the number of
  /// triangles removed.
  std::size_t retractAndRegrow(const std::vector<int>& loop);
  /// Marks every front edge still active (made by hole filling, never processed) a boundary
  /// edge, and tells the observer, so that the events account for every open edge.
  void retireActiveFront();
  /// The rule every new triangle (a,b,c) obeys, whichever step proposes it: well shaped; each
  /// edge glued to a front edge running its way without folding, or new and local; along the
  /// surface, vertex fans flat, no conflict with the mesh (nor with `pending`, a triangle about
  /// to be added with it, whose normal is `pending_normal`) and not lying over it.
  bool admissible(int a, int b, int c, const IndexedTriangle* pending = nullptr,
                  const Eigen::Vector3d* pending_normal = nullptr);
  /// Gluing front edge s->t to a triangle whose third vertex is x stays within the fold limit.
  bool foldFree(int s, int t, int x) const;
  /// The fans at the vertices of (a,b,c) stay embedded in their tangent planes.
  bool fansStayFlat(int a, int b, int c) const;
  /// The normal of v's plane: its surface normal where its neighbourhood is planar, else the
  /// fitted plane's where it bends no more than a crease (kCreaseVariation); zero elsewhere.
  Eigen::Vector3d planeNormal(int v) const;
  /// A triangle of normal n lies within the surface deviation angle of a plane.
  bool alongPlane(const Eigen::Vector3d& n, const Eigen::Vector3d& plane) const;
  /// Seen along its normal, (a,b,c) covers a free point of its vertices' lists that lies within
  /// kCoverDepth times its size of its plane.
  bool coversFreePoints(int a, int b, int c);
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

  /// Whether front vertices a and b lie on one front loop. Walks both loops in step, so the cost
  /// is that of the shorter walk: the arc between them, or the shorter of two loops.
  bool sameLoop(int a, int b) const;
  /// The front loop through v has fewer than `edges` edges (walks at most that far).
  bool loopShorterThan(int v, int edges) const;
  /// Whether (i, j, g), g a front vertex on neither front edge at i or j, would join two front
  /// loops of one component: that adds a handle.
  bool joinsTwoLoops(int i, int g) const;
  /// Whether such a handle may be made now.
  bool tunnelAllowed(int i, int g) const;
  /// The front loop through v runs round a tunnel rather than round a hole.
  bool roundTunnel(int v) const;
  /// The front loops through a and b are the two rims of a strip: they run alongside each other
  /// over the whole of the shorter one, facing the same way across the gap.
  bool stripBetween(int a, int b) const;
  /// The front loop through v, walked at most kMaxLoopWalk vertices.
  std::vector<int> loopFrom(int v) const;
  /// A second sheet near a vertex (PreparedCloud::sheet_gap) is looked for this many times its
  /// gap away: its triangles lie a little beyond its nearest points.
  static constexpr double kSheetDepth = 1.5;
  /// coversFreePoints(): depth, relative to the triangle's longest edge, and the margin of the
  /// barycentric coordinates inside which a point counts as covered.
  static constexpr double kCoverDepth = 0.5;
  static constexpr double kCoverMargin = 0.02;
  /// Loops are judged on at most this many of their vertices.
  static constexpr int kMaxLoopWalk = 4096;
  /// Mean |cos| between a loop's plane normal and the mesh normals along it, below which the
  /// loop lies across the surface (round a tunnel). Measured: tunnel loops of fertility and
  /// 3holes 0.22-0.70, tori 0.02-0.04; a flat hole at a scan's border 0.96; a hole on a sphere
  /// scores below 0.8 only once it spans 74 degrees of arc.
  static constexpr double kTunnelFacing = 0.8;
  /// stripBetween(): rims lie within kStripReach mean loop edges of each other along at least
  /// kStripShare of the shorter loop, whose edges number at least kStripEdges times
  /// min_tunnel_edges (shorter loops, a hole's, lie within that reach of anything near them);
  /// the mesh on both rims faces within 60 degrees of the same way.
  static constexpr double kStripReach = 2.5;
  static constexpr double kStripShare = 0.8;
  static constexpr int kStripEdges = 4;
  static constexpr double kStripFacing = 0.5;
  int partRoot(int v) const;
  void joinParts(const Triangle& t);

  bool findSeed(Triangle& seed);
  bool seedTriangleFor(int p, Triangle& seed, bool along_plane, bool edge_on);
  void orientSeed(Triangle& seed);
  double meshVote(const Triangle& seed, const Eigen::Vector3d& n);
  void drain();
  /// drain() with the fans at vertices off any plane judged too. The front first crosses a
  /// crease here: over the crease's fitted plane (its bisector) its fan is flat, and a front
  /// that reaches it sideways can otherwise cross it twisted and turn the next face over
  /// (measured: 2-18 % of a blue-noise cube's triangles inward). Retries and hole filling go
  /// without: at a thin ridge (an ear tip) the fitted plane is the sheets' own, over which the
  /// fan must fold, and what they add closes gaps rather than leading a front on.
  void firstPass();
  void retryBoundaries(std::vector<int>& edges);
  /// Drains what hole filling queued, then retries every boundary edge; whether it added any.
  bool retryOpenEdges();
  void processEdge(int i, int j);
  bool tryCandidate(int i, int j, int g);
  bool earFor(int s, int t, int x, const Eigen::Vector3d& n_st, const IndexedTriangle& pending,
              Ear& ear);
  /// Triangle (a,b,c) lies within max_surface_deviation of its vertices' kNN planes.
  bool alongSurface(int a, int b, int c) const;
  /// A scan sees surfaces from the front: triangle (a,b,c), seeds facing their sensors, does
  /// not face away from the sensors that saw its points by more than kBackFace. Such a back
  /// face is a pleat of the mesh, as over a noisy LiDAR wall (docs/algorithm.md §4 rule 10).
  /// True when the points have no sensor.
  bool facesSensors(int a, int b, int c) const;
  /// A scan's seed faces its sensors with a cosine of at least this (either way, before it is
  /// oriented): ring slivers seed no components.
  static constexpr double kEdgeOnSeed = 0.2;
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
  bool handles_waiting_ = false; ///< some edge refused a handle before the tunnel pass
  bool across_waiting_ = false;  ///< some triangle refused an edge across sheets before that
  bool across_allowed_ = false;  ///< acrossPass() has begun
  bool tunnel_pass_ = false;
  /// While set (firstPass()), fansStayFlat() judges fans at vertices whose neighbourhood is not
  /// planar too, in their fitted plane (docs/algorithm.md §4 rule 4).
  bool judge_rough_fans_ = false;
  bool handle_refused_ = false; ///< while an edge is processed: a candidate made a handle

  std::vector<int> seed_order_;
  std::size_t seed_cursor_ = 0;
  /// findSeed(): 0 while only seeds along their plane are taken, then 1, then 2 for a scan's
  /// seeds seen edge-on.
  int seed_round_ = 0;
  std::vector<char> finished_; ///< Adoption::finished, one flag a vertex (empty: none)
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();

  /// Union-find over components: part_of_[v] is a component id, parent_ links merged ones.
  std::vector<int> part_of_;
  mutable std::vector<int> parent_;

  /// Stamps: mark_[v] == mark_now_ marks v in the current pass. Whoever calls nextMark() ends
  /// the pass of anyone else: candidate collection finishes before admissible() runs.
  std::vector<std::uint32_t> mark_;
  std::uint32_t mark_now_ = 0;
  void nextMark() {
    if (++mark_now_ == 0) { // wrapped: old stamps would read as current
      std::fill(mark_.begin(), mark_.end(), 0u);
      mark_now_ = 1;
    }
  }
  std::vector<Candidate> candidates_;
  std::vector<int> nearby_; ///< scratch for grid queries
  /// planeNormal() of vertices without a surface normal, fitted once each: the fan test asks
  /// for them on every candidate at the vertex.
  mutable std::unordered_map<int, Eigen::Vector3d> fitted_normals_;

  int components_ = 0;
  std::size_t used_ = 0;
  std::size_t last_report_ = 0;
  std::size_t work_ = 0; ///< edges processed and seed points examined, for progress reports
  bool cancelled_ = false;
};

} // namespace detail
} // namespace pcl_ipd
