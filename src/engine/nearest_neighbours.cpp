// Exact kNN on a k-d tree of the points themselves. PCL's FLANN path costs a heap-allocated
// result per query and a copy of the cloud per tree; this one writes straight into the flat
// lists the engine reads, and visits the queries in tree order so that consecutive queries hit
// the same leaves in cache.
#include <pcl_ipd/engine/nearest_neighbours.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>

namespace pcl_ipd {
namespace {

// Small leaves keep the scans short; below ~8 the extra descent costs more than it saves.
constexpr int kLeafSize = 12;
// Below this distance a bound from the previous query is not trusted (KdTree::boundFrom).
constexpr double kLeastBound = 1e-140;
// Queries between two progress reports.
constexpr int kChunk = 16384;

struct Node {
  double split = 0;
  int dim = -1; ///< -1: leaf over sorted positions [a, b); else children a (low) and b (high)
  int a = 0, b = 0;
};

struct Hit {
  double d2;
  int index;
};

class KdTree {
public:
  explicit KdTree(const std::vector<Eigen::Vector3d>& points) {
    // Built on (position, index) records moved in place: the partitioning streams through
    // memory instead of chasing indices into the cloud, which matters at a million points.
    std::vector<Item> items(points.size());
    for (std::size_t p = 0; p < points.size(); ++p) items[p] = {points[p], static_cast<int>(p)};
    nodes_.reserve(2 * points.size() / kLeafSize + 2);
    if (!items.empty()) build(items, 0, static_cast<int>(items.size()));
    order_.resize(items.size());
    sorted_.resize(items.size());
    slot_.resize(items.size());
    for (std::size_t s = 0; s < items.size(); ++s) {
      order_[s] = items[s].index;
      sorted_[s] = items[s].p;
      slot_[items[s].index] = static_cast<int>(s);
    }
  }

  /// Point indices in leaf order: neighbouring entries are close in space.
  const std::vector<int>& order() const { return order_; }

  /// The k nearest points to p other than the point `self` (-1: none), into hits (size k),
  /// sorted.
  int query(const Eigen::Vector3d& p, int self, int k, Hit* hits) const {
    return search(p, self >= 0 ? slot_[self] : -1, k, hits);
  }

  /// The k nearest points to sorted position s other than itself, into hits (size k), sorted.
  /// `beyond2`, when finite, is a squared distance known to exceed that of the k-th nearest:
  /// the search starts pruning with it instead of waiting for k hits. The answer is the same.
  int query(int s, int k, Hit* hits,
            double beyond2 = std::numeric_limits<double>::infinity()) const {
    return search(sorted_[s], s, k, hits, beyond2);
  }

  /// A squared distance beyond the k-th nearest of sorted position t, from the k-th nearest
  /// distance of position s (found `found` of k): within it lie s and its k hits (triangle
  /// inequality), widened against rounding. Infinite when that says nothing.
  double boundFrom(int s, int found, int k, const Hit* hits, int t) const {
    if (found < k || k == 0) return std::numeric_limits<double>::infinity();
    const double r = (std::sqrt(hits[k - 1].d2) + (sorted_[t] - sorted_[s]).norm()) * (1 + 1e-9);
    // The widening is relative: squares near the subnormal range round in absolute steps
    // larger than it, so there (distances below ~1e-140) no bound is used.
    return r > kLeastBound ? r * r : std::numeric_limits<double>::infinity();
  }

private:
  // While searching, hits hold sorted positions, so that a leaf scan reads no index unless two
  // distances tie; the point indices replace them at the end.
  struct Query {
    Eigen::Vector3d p;
    int self;
    int k;
    Hit* hits;
    int count;
    double beyond2; // no hit lies farther (squared), k of them lie nearer
    double worst() const { return count < k ? beyond2 : hits[k - 1].d2; }
  };

  // Equal distances rank by point index, whatever the tree's layout.
  bool before(double d2, int s, const Hit& h) const {
    return d2 < h.d2 || (d2 == h.d2 && order_[s] < order_[h.index]);
  }

  int search(const Eigen::Vector3d& p, int self, int k, Hit* hits,
             double beyond2 = std::numeric_limits<double>::infinity()) const {
    Query q{p, self, k, hits, 0, beyond2};
    double offset[3] = {0, 0, 0};
    search(0, 0.0, offset, q);
    for (int e = 0; e < q.count; ++e) hits[e].index = order_[hits[e].index];
    return q.count;
  }

  struct Item {
    Eigen::Vector3d p;
    int index;
  };

  int build(std::vector<Item>& items, int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Eigen::Vector3d lo = items[begin].p, hi = lo;
    for (int s = begin + 1; s < end; ++s) {
      lo = lo.cwiseMin(items[s].p);
      hi = hi.cwiseMax(items[s].p);
    }
    int dim = 0;
    (hi - lo).maxCoeff(&dim);
    if (end - begin <= kLeafSize || !(hi[dim] > lo[dim])) {
      // Coincident points cannot be split in space; one leaf holds them all.
      nodes_[id].a = begin;
      nodes_[id].b = end;
      return id;
    }
    const int mid = begin + (end - begin) / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [dim](const Item& u, const Item& v) {
                       return u.p[dim] < v.p[dim] || (u.p[dim] == v.p[dim] && u.index < v.index);
                     });
    const double split = items[mid].p[dim];
    const int low = build(items, begin, mid);
    const int high = build(items, mid, end);
    nodes_[id].split = split;
    nodes_[id].dim = dim;
    nodes_[id].a = low;
    nodes_[id].b = high;
    return id;
  }

  // `offset` holds, per axis, how far p lies outside the node's cell along that axis (as far as
  // the splits above tell); `min_d2` is their sum of squares, a lower bound on any distance in
  // the node.
  void search(int id, double min_d2, double* offset, Query& q) const {
    const Node& node = nodes_[id];
    if (node.dim < 0) {
      for (int s = node.a; s < node.b; ++s) {
        if (s == q.self) continue;
        const double d2 = (sorted_[s] - q.p).squaredNorm();
        if (d2 > q.beyond2 || (q.count == q.k && !before(d2, s, q.hits[q.k - 1]))) continue;
        int at = q.count < q.k ? q.count++ : q.k - 1;
        while (at > 0 && before(d2, s, q.hits[at - 1])) {
          q.hits[at] = q.hits[at - 1];
          --at;
        }
        q.hits[at] = {d2, s};
      }
      return;
    }
    const double diff = q.p[node.dim] - node.split;
    const int near = diff < 0 ? node.a : node.b;
    const int far = diff < 0 ? node.b : node.a;
    search(near, min_d2, offset, q);
    const double old = offset[node.dim];
    const double far_d2 = min_d2 - old * old + diff * diff;
    // Strict: a subtree that can only tie the k-th distance is skipped, which keeps clouds of
    // many coincident points linear instead of quadratic.
    if (far_d2 < q.worst()) {
      offset[node.dim] = diff;
      search(far, far_d2, offset, q);
      offset[node.dim] = old;
    }
  }

  std::vector<int> order_; // point index at each sorted position
  std::vector<int> slot_;  // sorted position of each point
  std::vector<Eigen::Vector3d> sorted_;
  std::vector<Node> nodes_;
};

// Points with more than k exact copies: the search stops at the first k copies it meets, which
// the tree's layout picks. Every copy in such a group is crowded, so sorting the crowded points
// by position gathers whole groups, and each copy gets the lowest-index others: what "equal
// distances by index" promises, and what tells the engine which copy to keep.
void listLowestCopies(const std::vector<Eigen::Vector3d>& points, const std::vector<char>& crowded,
                      int k, std::vector<int>& neighbours) {
  std::vector<int> group;
  for (int p = 0; p < static_cast<int>(points.size()); ++p)
    if (crowded[p]) group.push_back(p);
  const auto before = [&](int u, int v) {
    const Eigen::Vector3d &a = points[u], &b = points[v];
    if (a.x() != b.x()) return a.x() < b.x();
    if (a.y() != b.y()) return a.y() < b.y();
    if (a.z() != b.z()) return a.z() < b.z();
    return u < v;
  };
  std::sort(group.begin(), group.end(), before);
  for (std::size_t g0 = 0; g0 < group.size();) {
    std::size_t g1 = g0 + 1;
    while (g1 < group.size() && points[group[g1]] == points[group[g0]]) ++g1;
    for (std::size_t m = g0; m < g1; ++m) {
      int* dst = neighbours.data() + static_cast<std::size_t>(group[m]) * k;
      int e = 0;
      for (std::size_t o = g0; o < g1 && e < k; ++o)
        if (o != m) dst[e++] = group[o];
    }
    g0 = g1;
  }
}

} // namespace

void nearestNeighboursAmong(const std::vector<Eigen::Vector3d>& points,
                            const std::vector<char>& usable, const std::vector<int>& queries, int k,
                            const NeighbourSink& sink) {
  k = std::max(k, 0);
  std::vector<int> index;
  std::vector<Eigen::Vector3d> kept;
  std::vector<int> compact(points.size(), -1);
  for (std::size_t p = 0; p < points.size(); ++p)
    if (usable[p]) {
      compact[p] = static_cast<int>(index.size());
      index.push_back(static_cast<int>(p));
      kept.push_back(points[p]);
    }
  if (kept.empty() || k == 0) return;
  const KdTree tree(kept);
  const int m = static_cast<int>(queries.size());
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    std::vector<Hit> hits(k);
    std::vector<int> list(k);
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int q = 0; q < m; ++q) {
      const int p = queries[q];
      const int found = tree.query(points[p], compact[p], k, hits.data());
      // The tree reports compact indices; ties by compact index are ties by point index.
      for (int e = 0; e < found; ++e) list[e] = index[hits[e].index];
      sink(q, list.data(), found);
    }
  }
}

void nearestNeighboursAmong(const std::vector<Eigen::Vector3d>& points,
                            const std::vector<char>& usable, const std::vector<int>& queries, int k,
                            std::vector<int>& neighbours) {
  k = std::max(k, 0);
  neighbours.assign(queries.size() * static_cast<std::size_t>(k), -1);
  nearestNeighboursAmong(points, usable, queries, k, [&](int q, const int* list, int found) {
    std::copy(list, list + found, neighbours.data() + static_cast<std::size_t>(q) * k);
  });
}

bool nearestNeighbours(const std::vector<Eigen::Vector3d>& points, int k,
                       std::vector<int>& neighbours, const ProgressCallback& progress) {
  const int n = static_cast<int>(points.size());
  k = std::max(k, 0);
  neighbours.assign(static_cast<std::size_t>(n) * k, -1);
  if (n == 0 || k == 0) return true;
  const KdTree tree(points);
  const std::vector<int>& order = tree.order();
  std::vector<char> crowded(n, 0); // k exact copies or more around
  bool cancelled = false;
  for (int begin = 0; begin < n && !cancelled; begin += kChunk) {
    const int end = std::min(n, begin + kChunk);
#ifdef _OPENMP
#pragma omp parallel
#endif
    {
      std::vector<Hit> hits(k);
      int last = -1, last_found = 0; // this thread's previous query, next to this one in space
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
      for (int s = begin; s < end; ++s) {
        const double beyond2 = last < 0 ? std::numeric_limits<double>::infinity()
                                        : tree.boundFrom(last, last_found, k, hits.data(), s);
        const int found = tree.query(s, k, hits.data(), beyond2);
        last = s;
        last_found = found;
        int* dst = neighbours.data() + static_cast<std::size_t>(order[s]) * k;
        for (int e = 0; e < found; ++e) dst[e] = hits[e].index;
        crowded[order[s]] = found == k && hits[k - 1].d2 == 0;
      }
    }
    if (progress) {
      Progress pr;
      pr.stage = "neighbours";
      pr.done = static_cast<std::size_t>(end);
      pr.total = static_cast<std::size_t>(n);
      cancelled = !progress(pr);
    }
  }
  if (!cancelled) listLowestCopies(points, crowded, k, neighbours);
  return !cancelled;
}

} // namespace pcl_ipd
