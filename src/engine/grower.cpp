// The region-growing loop (paper §III): active edges, their candidates and the topological
// cases of docs/algorithm.md §5, boundary retries and the retraction of stuck holes.
#include "engine/grower.h"

#include "engine/energy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace pcl_ipd {
namespace detail {

Grower::Grower(const PreparedCloud& cloud, const Parameters& params,
               const EngineCallbacks& callbacks)
    : cloud_(cloud), pos_(cloud.pos), params_(params), callbacks_(callbacks),
      sin_min_angle_(std::sin(params.min_triangle_angle)),
      cos_max_deviation_(std::cos(params.max_normal_deviation)),
      cos_surface_deviation_(std::cos(params.max_surface_deviation)),
      cos_preferred_fold_(std::cos(params.preferred_max_fold)),
      mesh_(static_cast<int>(cloud.pos.size())),
      // Finest grid cells of about two spacings, a triangle's size: a query then visits few cells.
      grid_(0.625 * std::max(1.0, cloud.median_reach), 2 * cloud.usable_count),
      integrity_(cloud.pos, mesh_, grid_), part_of_(cloud.pos.size(), -1),
      mark_(cloud.pos.size(), 0) {
  // About two triangles per point (Euler); reserving spares the large copies of regrowth.
  mesh_.reserve(2 * cloud.usable_count + 64);
  const int n = static_cast<int>(pos_.size());
  // Paper §III.A step 1: the topmost point first; the index breaks ties deterministically.
  // Sorted as (height, index) pairs: a sort that looked the heights up by index would miss the
  // cache on every comparison of a large cloud.
  std::vector<std::pair<double, int>> by_height;
  by_height.reserve(cloud.usable_count);
  for (int p = 0; p < n; ++p)
    if (cloud.usable[p]) {
      by_height.emplace_back(-pos_[p].dot(params_.up), p);
      centroid_ += pos_[p];
    }
  centroid_ /= static_cast<double>(std::max<std::size_t>(1, by_height.size()));
  if (cloud.has_outward_centre) centroid_ = cloud.outward_centre;
  std::sort(by_height.begin(), by_height.end());
  seed_order_.reserve(by_height.size());
  for (const auto& h : by_height) seed_order_.push_back(h.second);
}

Eigen::Vector3d Grower::triangleNormal(int a, int b, int c) const {
  return (pos_[b] - pos_[a]).cross(pos_[c] - pos_[a]).normalized();
}

bool Grower::wellShaped(int a, int b, int c) const {
  return sinMinAngle(pos_[a], pos_[b], pos_[c]) >= sin_min_angle_;
}

// A glued front edge s->t keeps the mesh unfolded when the new triangle's vertex x lies in
// front of it, seen from the triangle that edge already has.
bool Grower::foldFree(int s, int t, int x) const {
  const int e = mesh_.findEdge(s, t);
  return foldAllowed(pos_[s], pos_[t], mesh_.normal(mesh_.frontTriangle(e)), pos_[x],
                     cos_max_deviation_);
}

bool Grower::reportProgress(const char* stage) {
  if (cancelled_) return false;
  if (!callbacks_.progress) return true;
  Progress p;
  p.stage = stage;
  p.done = used_;
  p.total = cloud_.usable_count;
  p.triangles = mesh_.triangles().size();
  if (!callbacks_.progress(p)) cancelled_ = true;
  return !cancelled_;
}

int Grower::partRoot(int v) const {
  int p = part_of_[v];
  if (p < 0) return -1;
  while (parent_[p] != p) p = parent_[p] = parent_[parent_[p]];
  return p;
}

// Triangles of one component always touch it; a triangle touching two joins them.
void Grower::joinParts(const Triangle& t) {
  int root = -1;
  for (int v : t) {
    const int r = partRoot(v);
    if (r < 0) continue;
    if (root < 0)
      root = r;
    else if (r != root)
      parent_[std::max(r, root)] = std::min(r, root), root = std::min(r, root);
  }
  if (root < 0) {
    root = static_cast<int>(parent_.size());
    parent_.push_back(root);
  }
  for (int v : t)
    if (part_of_[v] < 0) part_of_[v] = root;
}

void Grower::commit(const Triangle& t, int from, int to) {
  joinParts(t);
  for (int v : t)
    if (mesh_.kind(v) == VertexKind::Free) ++used_;
  const int id = mesh_.addTriangle(t, triangleNormal(t[0], t[1], t[2]), new_front_);
  grid_.insert(id, pos_[t[0]], pos_[t[1]], pos_[t[2]]);
  for (const auto& e : new_front_) queue_.push_back(e);
  if (callbacks_.observer) callbacks_.observer->triangle(t, from, to);
  if (mesh_.triangles().size() - last_report_ >= kReportEvery) {
    last_report_ = mesh_.triangles().size();
    reportProgress("growth");
  }
}

void Grower::run() {
  if (!queue_.empty()) { // resumed: the adopted mesh's front grows before any seed
    firstPass();
    std::vector<int> mine;
    mine.swap(boundary_edges_);
    retryBoundaries(mine);
    settled_.insert(settled_.end(), mine.begin(), mine.end());
  }
  Triangle seed;
  while (!cancelled_ && findSeed(seed)) {
    const int component = components_++;
    commit(seed, -1, -1);
    if (callbacks_.observer) callbacks_.observer->seed(component, seed);
    firstPass();
    // Only this component's edges: retrying every earlier one per component is quadratic.
    std::vector<int> mine;
    mine.swap(boundary_edges_);
    retryBoundaries(mine);
    settled_.insert(settled_.end(), mine.begin(), mine.end());
    if (callbacks_.observer) callbacks_.observer->componentDone(component);
  }
  // Once everything is seeded, fronts of different components may meet and zip.
  retryBoundaries(settled_);
  if (!cancelled_) reportProgress("growth");
}

bool Grower::acrossPass() {
  across_allowed_ = true;
  if (!across_waiting_ || cancelled_) return false;
  return retryOpenEdges();
}

bool Grower::tunnelPass() {
  tunnel_pass_ = true;
  if (!handles_waiting_ || cancelled_) return false;
  return retryOpenEdges();
}

bool Grower::retryOpenEdges() {
  const std::size_t before = mesh_.triangles().size();
  drain(); // what hole filling queued
  settled_.insert(settled_.end(), boundary_edges_.begin(), boundary_edges_.end());
  boundary_edges_.clear();
  retryBoundaries(settled_);
  return mesh_.triangles().size() != before;
}

void Grower::drain() {
  while (!queue_.empty() && !cancelled_) {
    const auto [i, j] = queue_.front();
    queue_.pop_front();
    processEdge(i, j);
    if (++work_ % kReportEvery == 0) reportProgress("growth");
  }
}

void Grower::firstPass() {
  judge_rough_fans_ = true;
  drain();
  judge_rough_fans_ = false;
}

// Edges that found nothing may find a candidate once the mesh around them has grown (the
// paper's criticism (3) of IPD's fixed regions). Edges still boundary afterwards stay in `edges`.
void Grower::retryBoundaries(std::vector<int>& edges) {
  for (int pass = 0; pass < params_.retry_passes && !cancelled_; ++pass) {
    const std::size_t before = mesh_.triangles().size();
    std::vector<int> batch;
    batch.swap(edges);
    for (int e : batch) {
      if (mesh_.status(e) != EdgeStatus::Boundary) continue;
      const int a = mesh_.edgeVertex(e, 0), b = mesh_.edgeVertex(e, 1);
      mesh_.setStatus(e, EdgeStatus::Active);
      queue_.push_back(mesh_.isFrontEdge(a, b) ? std::make_pair(a, b) : std::make_pair(b, a));
    }
    // processEdge files the edges that fail again in boundary_edges_.
    std::vector<int> saved;
    saved.swap(boundary_edges_);
    drain();
    edges.swap(boundary_edges_);
    boundary_edges_.swap(saved);
    if (mesh_.triangles().size() == before) break;
  }
}

void Grower::remove(int t) {
  const Triangle tri = mesh_.triangles()[t];
  mesh_.removeTriangle(t, new_front_);
  if (callbacks_.observer) callbacks_.observer->removed(tri);
  for (int v : tri)
    if (mesh_.kind(v) == VertexKind::Free) --used_;
  for (const auto& e : new_front_) queue_.push_back(e);
}

std::vector<Triangle> Grower::peelAround(const std::vector<int>& loop) {
  std::vector<int> around;
  for (int v : loop)
    mesh_.forEachEdge(v, [&](int e, int) {
      for (int side = 0; side < 2; ++side) {
        const int t = mesh_.edgeTriangle(e, side);
        if (t >= 0 && std::find(around.begin(), around.end(), t) == around.end())
          around.push_back(t);
      }
    });
  std::sort(around.begin(), around.end());
  std::vector<Triangle> removed;
  // Peeling one triangle can make its neighbour removable; a few sweeps reach them all.
  for (bool changed = true; changed;) {
    changed = false;
    for (int t : around)
      if (mesh_.alive(t) && mesh_.removable(t)) {
        removed.push_back(mesh_.triangles()[t]);
        remove(t);
        changed = true;
      }
  }
  return removed;
}

std::size_t Grower::retractAndRegrow(const std::vector<int>& loop) {
  const std::size_t removed = peelAround(loop).size();
  drain();
  return removed;
}

void Grower::retireActiveFront() {
  for (int v = 0; v < mesh_.vertexCount(); ++v) {
    const int w = mesh_.frontOut(v);
    if (w < 0) continue;
    const int e = mesh_.findEdge(v, w);
    if (mesh_.status(e) != EdgeStatus::Active) continue;
    mesh_.setStatus(e, EdgeStatus::Boundary);
    if (callbacks_.observer) callbacks_.observer->boundary(v, w);
  }
}

void Grower::processEdge(int i, int j) {
  if (!mesh_.isFrontEdge(i, j)) return; // consumed since it was queued
  const int e = mesh_.findEdge(i, j);
  if (mesh_.status(e) != EdgeStatus::Active) return;
  const int t0 = mesh_.frontTriangle(e);
  const int k = mesh_.thirdVertex(t0, i, j);
  const Eigen::Vector3d nij = mesh_.normal(t0);
  const InfluenceRegion region =
      buildRegion(mesh_, pos_, i, j, nij, params_.theta, cos_max_deviation_);

  // Candidates: kNN(Pi) and kNN(Pj), plus the front neighbours so that ears can always close.
  nextMark();
  candidates_.clear();
  const auto consider = [&](int g) {
    if (g < 0 || g == i || g == j || g == k || mark_[g] == mark_now_) return;
    mark_[g] = mark_now_;
    if (!region.contains(pos_[g]) || mesh_.kind(g) == VertexKind::Fixed) return;
    const CandidateMeasure m = measureCandidate(pos_[i], pos_[j], pos_[g], params_.energy);
    if (!(m.sin_min_angle >= sin_min_angle_)) return;
    const int tier = m.normal.dot(nij) < cos_preferred_fold_ ? 1 : 0;
    candidates_.push_back({m.energy, g, tier});
  };
  consider(mesh_.frontIn(i));
  consider(mesh_.frontOut(j));
  for (int v : {i, j}) {
    const int* nb = cloud_.neighbours(v);
    for (int s = 0; s < cloud_.neighbourCount(v); ++s) consider(nb[s]);
  }
  std::sort(candidates_.begin(), candidates_.end());
  const std::vector<Candidate>& ranked = candidates_;
  int chosen = -1;
  handle_refused_ = false;
  for (std::size_t c = 0; c < ranked.size() && chosen == -1; ++c)
    if (tryCandidate(i, j, ranked[c].index)) chosen = ranked[c].index;
  if (callbacks_.observer) {
    std::vector<int> order(ranked.size());
    for (std::size_t c = 0; c < ranked.size(); ++c) order[c] = ranked[c].index;
    callbacks_.observer->edge(i, j, order, chosen);
  }
  if (chosen != -1) return;

  mesh_.setStatus(e, EdgeStatus::Boundary);
  boundary_edges_.push_back(e);
  handles_waiting_ = handles_waiting_ || handle_refused_;
  if (callbacks_.observer) callbacks_.observer->boundary(i, j);
}

// Every new triangle, whichever step proposes it (an active edge, the ear of a front merge, a
// hole being closed), passes this one rule (docs/algorithm.md §4).
bool Grower::admissible(int a, int b, int c, const IndexedTriangle* pending,
                        const Eigen::Vector3d* pending_normal) {
  if (!finished_.empty() && (finished_[a] || finished_[b] || finished_[c])) return false;
  if (!wellShaped(a, b, c)) return false;
  const Triangle t = {a, b, c};
  for (int s = 0; s < 3; ++s) {
    const int u = t[s], v = t[(s + 1) % 3], x = t[(s + 2) % 3];
    // The pending triangle traverses v->u: this edge glues to it.
    bool onPending = false;
    for (int q = 0; pending && q < 3; ++q)
      onPending = onPending || (pending->id[q] == v && pending->id[(q + 1) % 3] == u);
    if (onPending) {
      if (!foldAllowed(pos_[u], pos_[v], *pending_normal, pos_[x], cos_max_deviation_))
        return false;
    } else if (mesh_.findEdge(u, v) != -1) {
      // An existing edge may only be glued: a front edge running the way the triangle needs.
      if (!mesh_.isFrontEdge(u, v) || !foldFree(u, v, x)) return false;
    } else if (!cloud_.local(u, v)) {
      return false;
    } else if (!across_allowed_ && cloud_.acrossSheets(u, v)) {
      // From face to face of a plate only once nothing else fits: an undersampled rim has no
      // other way round, but taken early such an edge lets growth step through the plate.
      across_waiting_ = true;
      return false;
    }
  }
  if (!alongSurface(a, b, c) || !facesSensors(a, b, c) || !fansStayFlat(a, b, c)) return false;
  // Triangles that do not intersect can still overlap along the surface: on a curved surface a
  // long edge (across a gap in the sampling) passes under its neighbours. Such a stack is a fold
  // that later leaves holes that nothing can close, or handles. Near a second sheet, a mesh
  // that faces the same way on both has stepped from one to the other, and a triangle that
  // covers free points cuts across a rim (docs/algorithm.md §4, rules 7-9).
  const double gap = std::max({cloud_.sheet_gap[a], cloud_.sheet_gap[b], cloud_.sheet_gap[c]});
  if (gap > 0 && coversFreePoints(a, b, c)) return false;
  return integrity_.clear(a, b, c, pending, kSheetDepth * gap);
}

// The topological cases of docs/algorithm.md §5 for the new triangle (i, j, g) on front edge i->j.
bool Grower::tryCandidate(int i, int j, int g) {
  if (!admissible(i, j, g)) return false;
  const bool has_ig = mesh_.findEdge(i, g) != -1;
  const bool has_jg = mesh_.findEdge(j, g) != -1;
  const Triangle t = {i, j, g};
  const bool merge = mesh_.kind(g) == VertexKind::Front && !has_ig && !has_jg;
  // Case E between two loops of one component adds a handle (genus + 1): see tunnelAllowed().
  if (merge && joinsTwoLoops(i, g) && !tunnelAllowed(i, g)) {
    handle_refused_ = true;
    return false;
  }
  if (!merge) { // A: free point, B/C: ear at i or j, D: a loop of three closes
    commit(t, i, j);
    return true;
  }

  // Case E: g is a front vertex elsewhere. (i,j,g) alone would pinch g, so it is taken only
  // together with an ear that closes one of the two gaps it opens at g.
  const IndexedTriangle pending = integrity_.make(i, j, g);
  const Eigen::Vector3d nt = triangleNormal(i, j, g);
  Ear best{{-1, -1, -1}, 0}, ear{{-1, -1, -1}, 0};
  bool found = false;
  const int w = mesh_.frontOut(g), u = mesh_.frontIn(g);
  if (earFor(i, g, w, nt, pending, ear)) { // gap between i->g and g->w
    best = ear;
    found = true;
  }
  if (earFor(g, j, u, nt, pending, ear) && (!found || ear.energy < best.energy)) {
    best = ear; // gap between u->g and g->j
    found = true;
  }
  if (!found) return false;
  commit(t, i, j);
  commit(best.tri, i, j);
  return true;
}

// The ear on the front edge s->t that (i,j,g) is about to create, with x the front neighbour
// on the far side of g: triangle (s, t, x). `n_st` is the pending triangle's normal.
bool Grower::earFor(int s, int t, int x, const Eigen::Vector3d& n_st,
                    const IndexedTriangle& pending, Ear& ear) {
  if (x < 0 || x == s || x == t) return false;
  for (int v : pending.id)
    if (v == x) return false;
  const InfluenceRegion region =
      buildRegion(mesh_, pos_, s, t, n_st, params_.theta, cos_max_deviation_);
  if (!region.contains(pos_[x]) || !admissible(s, t, x, &pending, &n_st)) return false;
  ear.tri = {s, t, x};
  ear.energy = candidateEnergy(pos_[s], pos_[t], pos_[x], params_.energy);
  return true;
}

} // namespace detail
} // namespace pcl_ipd
