#include "engine/grower.h"

#include "engine/energy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace pcl_ipd {
namespace detail {
namespace {

// Triangles, or processed edges and seed candidates, between two progress reports: small enough
// for a responsive cancel, large enough to cost nothing.
constexpr std::size_t kReportEvery = 4096;

} // namespace

Grower::Grower(const PreparedCloud& cloud, const Parameters& params,
               const EngineCallbacks& callbacks)
    : cloud_(cloud), pos_(cloud.pos), params_(params), callbacks_(callbacks),
      sin_min_angle_(std::sin(params.min_triangle_angle)),
      cos_max_deviation_(std::cos(params.max_normal_deviation)),
      cos_surface_deviation_(std::cos(params.max_surface_deviation)),
      cos_preferred_fold_(std::cos(params.preferred_max_fold)),
      mesh_(static_cast<int>(cloud.pos.size())),
      grid_(std::max(1.0, cloud.median_reach), 2 * cloud.usable_count),
      integrity_(cloud.pos, mesh_, grid_), seed_rejected_(cloud.pos.size(), 0),
      mark_(cloud.pos.size(), 0) {
  const int n = static_cast<int>(pos_.size());
  // Paper §III.A step 1: the topmost point first; the index breaks ties deterministically.
  std::vector<double> height(n, 0.0);
  for (int p = 0; p < n; ++p)
    if (cloud.usable[p]) {
      seed_order_.push_back(p);
      height[p] = pos_[p].dot(params_.up);
      centroid_ += pos_[p];
    }
  centroid_ /= static_cast<double>(std::max<std::size_t>(1, seed_order_.size()));
  std::sort(seed_order_.begin(), seed_order_.end(), [&](int a, int b) {
    return height[a] > height[b] || (height[a] == height[b] && a < b);
  });
}

Eigen::Vector3d Grower::triangleNormal(int a, int b, int c) const {
  return (pos_[b] - pos_[a]).cross(pos_[c] - pos_[a]).normalized();
}

IndexedTriangle Grower::indexed(const Triangle& t) const {
  IndexedTriangle it;
  for (int s = 0; s < 3; ++s) {
    it.id[s] = t[s];
    it.p[s] = pos_[t[s]];
  }
  return it;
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

bool Grower::alongSurface(int a, int b, int c) const {
  const Eigen::Vector3d n = triangleNormal(a, b, c);
  for (int v : {a, b, c}) {
    const Eigen::Vector3d& s = cloud_.surface_normals[v];
    if (s.squaredNorm() > 0 && std::abs(n.dot(s)) < cos_surface_deviation_) return false;
  }
  return true;
}

namespace {

// Corner of triangle (v, a, b) at v as an angular interval in the plane with basis (u, w).
struct Corner {
  double start, width;
};

bool cornerOf(const Eigen::Vector3d& v, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
              const Eigen::Vector3d& n, const Eigen::Vector3d& u, const Eigen::Vector3d& w,
              Corner& c) {
  const Eigen::Vector3d da = a - v, db = b - v;
  const double aa = std::atan2(da.dot(w), da.dot(u)), ab = std::atan2(db.dot(w), db.dot(u));
  if (da.cross(db).dot(n) <= 0) return false; // winds the other way round the tangent plane
  c.start = aa;
  c.width = std::remainder(ab - aa, 2 * M_PI);
  if (c.width < 0) c.width += 2 * M_PI;
  return true;
}

bool cornersOverlap(const Corner& x, const Corner& y) {
  // Shared edges make corners touch; only a positive overlap counts.
  constexpr double kSlack = 1e-9;
  const auto ahead = [](double from, double to) {
    const double d = std::remainder(to - from, 2 * M_PI);
    return d < 0 ? d + 2 * M_PI : d;
  };
  return ahead(x.start, y.start) < x.width - kSlack || ahead(y.start, x.start) < y.width - kSlack;
}

} // namespace

// At a vertex whose neighbourhood is planar, the fan of triangles must stay a fan when seen
// along the surface normal: the new corner may neither overlap an existing one nor wind the
// other way. On a curved surface two such corners can avoid each other in 3D (one chord passes
// under the other), so the triangle test alone lets the fan wrap over itself.
bool Grower::fansStayFlat(int a, int b, int c) const {
  const Triangle t = {a, b, c};
  const Eigen::Vector3d nt = triangleNormal(a, b, c);
  for (int s = 0; s < 3; ++s) {
    const int v = t[s];
    Eigen::Vector3d n = cloud_.surface_normals[v];
    if (n.squaredNorm() == 0 || mesh_.kind(v) == VertexKind::Free) continue;
    if (n.dot(nt) < 0) n = -n;
    const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
    Corner mine, other;
    if (!cornerOf(pos_[v], pos_[t[(s + 1) % 3]], pos_[t[(s + 2) % 3]], n, u, w, mine)) return false;
    bool ok = true;
    mesh_.forEachEdge(v, [&](int e, int) {
      for (int side = 0; side < 2 && ok; ++side) {
        const int id = mesh_.edgeTriangle(e, side);
        if (id < 0) continue;
        const Triangle& o = mesh_.triangles()[id];
        const int k = o[0] == v ? 0 : (o[1] == v ? 1 : 2);
        // Each triangle is met once per incident edge; testing it twice is harmless.
        if (!cornerOf(pos_[v], pos_[o[(k + 1) % 3]], pos_[o[(k + 2) % 3]], n, u, w, other) ||
            cornersOverlap(mine, other))
          ok = false;
      }
    });
    if (!ok) return false;
  }
  return true;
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

void Grower::commit(const Triangle& t, int from, int to) {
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
  Triangle seed;
  while (!cancelled_ && findSeed(seed)) {
    const int component = components_++;
    commit(seed, -1, -1);
    if (callbacks_.observer) callbacks_.observer->seed(component, seed);
    drain();
    // Only this component's edges: retrying every earlier one per component is quadratic.
    retryBoundaries(boundary_edges_);
    settled_.insert(settled_.end(), boundary_edges_.begin(), boundary_edges_.end());
    boundary_edges_.clear();
    if (callbacks_.observer) callbacks_.observer->componentDone(component);
  }
  // Once everything is seeded, fronts of different components may meet and zip.
  retryBoundaries(settled_);
  if (!cancelled_) reportProgress("growth");
}

void Grower::drain() {
  while (!queue_.empty() && !cancelled_) {
    const auto [i, j] = queue_.front();
    queue_.pop_front();
    processEdge(i, j);
    if (++work_ % kReportEvery == 0) reportProgress("growth");
  }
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

std::size_t Grower::retractAndRegrow(const std::vector<int>& loop) {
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
  std::size_t removed = 0;
  // Peeling one triangle can make its neighbour removable; a few sweeps reach them all.
  for (bool changed = true; changed;) {
    changed = false;
    for (int t : around)
      if (mesh_.removable(t)) {
        const Triangle tri = mesh_.triangles()[t];
        mesh_.removeTriangle(t, new_front_);
        if (callbacks_.observer) callbacks_.observer->removed(tri);
        for (int v : tri)
          if (mesh_.kind(v) == VertexKind::Free) --used_;
        for (const auto& e : new_front_) queue_.push_back(e);
        ++removed;
        changed = true;
      }
  }
  drain();
  return removed;
}

bool Grower::findSeed(Triangle& seed) {
  for (; seed_cursor_ < seed_order_.size() && !cancelled_; ++seed_cursor_) {
    if (++work_ % kReportEvery == 0 && !reportProgress("growth")) return false;
    const int p = seed_order_[seed_cursor_];
    if (seed_rejected_[p] || mesh_.kind(p) != VertexKind::Free) continue;
    if (seedTriangleFor(p, seed)) return true;
    seed_rejected_[p] = 1;
  }
  return false;
}

bool Grower::seedTriangleFor(int p, Triangle& seed) {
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

  // Paper §III.A step 3: R from kNN(P) and kNN(Q) minimising E0.
  ++mark_now_;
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
  for (const Candidate& c : candidates_) {
    if (!integrity_.fits(p, q, c.index)) continue;
    seed = {p, q, c.index};
    orientSeed(seed);
    return true;
  }
  return false;
}

// How strongly the mesh triangles near the seed agree with its winding (positive) or disagree.
// Across a bend between two consistently oriented triangles, each centre lies on the far side
// of the other's tangent plane for a convex bend and on the near side for a concave one, so
// (n_t . d)(n_s . d) < 0 whatever the bend; on gentle bends the normals also simply agree.
double Grower::meshVote(const Triangle& seed, const Eigen::Vector3d& n) const {
  const Eigen::Vector3d c = (pos_[seed[0]] + pos_[seed[1]] + pos_[seed[2]]) / 3.0;
  double vote = 0;
  std::vector<int> seen;
  for (int v : seed) {
    const int* nb = cloud_.neighbours(v);
    for (int s = 0; s < cloud_.neighbourCount(v); ++s)
      mesh_.forEachEdge(nb[s], [&](int e, int) {
        const int t = mesh_.edgeTriangle(e, 0);
        if (std::find(seen.begin(), seen.end(), t) != seen.end()) return;
        seen.push_back(t);
        const Triangle& tri = mesh_.triangles()[t];
        const Eigen::Vector3d d = c - (pos_[tri[0]] + pos_[tri[1]] + pos_[tri[2]]) / 3.0;
        const double len = d.norm();
        if (!(len > 0)) return;
        const Eigen::Vector3d& nt = mesh_.normal(t);
        const double bend = -(nt.dot(d) / len) * (n.dot(d) / len);
        vote += (nt.dot(n) + 2.0 * bend) / len;
      });
  }
  return vote;
}

// Paper §III.A step 4: outward means along +z at the topmost point. That holds for the first
// seed only; later seeds follow the input normals, else the mesh already grown next to them,
// else the paper's rule, and a near-vertical seed far from everything points away from the
// centroid.
void Grower::orientSeed(Triangle& seed) const {
  const Eigen::Vector3d n = triangleNormal(seed[0], seed[1], seed[2]);
  double vote = 0;
  if (params_.use_input_normals) {
    const Eigen::Vector3d s =
        cloud_.normals[seed[0]] + cloud_.normals[seed[1]] + cloud_.normals[seed[2]];
    if (s.norm() > 0.5) vote = s.dot(n);
  }
  if (vote == 0 && !mesh_.triangles().empty()) vote = meshVote(seed, n);
  if (vote == 0) {
    const double up = n.dot(params_.up.normalized());
    if (std::abs(up) >= 0.1)
      vote = up;
    else
      vote = n.dot(pos_[seed[0]] - centroid_);
  }
  if (vote < 0) std::swap(seed[1], seed[2]);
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
  ++mark_now_;
  candidates_.clear();
  const auto consider = [&](int g) {
    if (g < 0 || g == i || g == j || g == k || mark_[g] == mark_now_) return;
    mark_[g] = mark_now_;
    if (mesh_.kind(g) == VertexKind::Fixed || !region.contains(pos_[g])) return;
    if (!wellShaped(i, j, g)) return;
    const int tier = triangleNormal(i, j, g).dot(nij) < cos_preferred_fold_ ? 1 : 0;
    candidates_.push_back({candidateEnergy(pos_[i], pos_[j], pos_[g], params_.energy), g, tier});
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
  for (std::size_t c = 0; c < ranked.size() && chosen == -1; ++c)
    if (tryCandidate(i, j, nij, ranked[c].index)) chosen = ranked[c].index;
  if (callbacks_.observer) {
    std::vector<int> order(ranked.size());
    for (std::size_t c = 0; c < ranked.size(); ++c) order[c] = ranked[c].index;
    callbacks_.observer->edge(i, j, order, chosen);
  }
  if (chosen != -1) return;

  mesh_.setStatus(e, EdgeStatus::Boundary);
  boundary_edges_.push_back(e);
  if (callbacks_.observer) callbacks_.observer->boundary(i, j);
}

// Cases A-E of algorithm.md §11.4 for the new triangle (i, j, g).
bool Grower::tryCandidate(int i, int j, const Eigen::Vector3d& nij, int g) {
  const bool has_ig = mesh_.findEdge(i, g) != -1;
  const bool has_jg = mesh_.findEdge(j, g) != -1;
  // An existing edge may only be glued: a front edge running the way the new triangle needs.
  if (has_ig ? !mesh_.isFrontEdge(g, i) : !cloud_.local(i, g)) return false;
  if (has_jg ? !mesh_.isFrontEdge(j, g) : !cloud_.local(j, g)) return false;
  if (!foldAllowed(pos_[i], pos_[j], nij, pos_[g], cos_max_deviation_)) return false;
  if (!alongSurface(i, j, g) || !fansStayFlat(i, j, g)) return false;
  if (has_ig && !foldFree(g, i, j)) return false;
  if (has_jg && !foldFree(j, g, i)) return false;
  if (!integrity_.fits(i, j, g)) return false;

  const Triangle t = {i, j, g};
  const bool merge = mesh_.kind(g) == VertexKind::Front && !has_ig && !has_jg;
  if (merge && integrity_.coversMesh(i, j, g)) return false;
  if (!merge) { // A: free point, B/C: ear at i or j, D: a loop of three closes
    commit(t, i, j);
    return true;
  }

  // Case E: g is a front vertex elsewhere. (i,j,g) alone would pinch g, so it is taken only
  // together with an ear that closes one of the two gaps it opens at g.
  const IndexedTriangle pending = indexed(t);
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
  if (!wellShaped(s, t, x)) return false;
  // Edges of the ear besides s->t: t->x and x->s; each must be new or a front edge to glue.
  const bool has_tx = mesh_.findEdge(t, x) != -1, has_xs = mesh_.findEdge(x, s) != -1;
  if (has_tx ? !mesh_.isFrontEdge(t, x) : !cloud_.local(t, x)) return false;
  if (has_xs ? !mesh_.isFrontEdge(x, s) : !cloud_.local(x, s)) return false;
  if (!foldAllowed(pos_[s], pos_[t], n_st, pos_[x], cos_max_deviation_)) return false;
  if (!alongSurface(s, t, x) || !fansStayFlat(s, t, x)) return false;
  if (has_tx && !foldFree(t, x, s)) return false;
  if (has_xs && !foldFree(x, s, t)) return false;
  const InfluenceRegion region =
      buildRegion(mesh_, pos_, s, t, n_st, params_.theta, cos_max_deviation_);
  if (!region.contains(pos_[x])) return false;
  if (!integrity_.fits(s, t, x, pending)) return false;
  ear.tri = {s, t, x};
  ear.energy = candidateEnergy(pos_[s], pos_[t], pos_[x], params_.energy);
  return true;
}

} // namespace detail
} // namespace pcl_ipd
