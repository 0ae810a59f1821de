// Partitioned growth (docs/algorithm.md §8): blocks grown on their own, oriented alike.
#include "engine/blocks.h"

#include "engine/grower.h"

#include <pcl_ipd/engine/index_mapping_observer.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <numeric>
#include <thread>
#include <tuple>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_ipd {
namespace detail {
namespace {

// Which block each point is in, whether it is a core point (its whole list in its block), and
// its index among its block's core points.
struct Plan {
  std::vector<int> block_of;
  std::vector<char> core;
  std::vector<int> local;
  std::vector<std::vector<int>> members; // core points of each block, ascending
};

Plan corePoints(const PreparedCloud& c, const std::vector<int>& starts) {
  const int n = static_cast<int>(c.pos.size());
  const int blocks = static_cast<int>(starts.size()) - 1;
  Plan plan;
  plan.block_of.assign(n, -1);
  for (int b = 0; b < blocks; ++b)
    for (int v = starts[b]; v < starts[b + 1]; ++v) plan.block_of[v] = b;
  plan.core.assign(n, 0);
  plan.local.assign(n, -1);
  plan.members.resize(blocks);
  for (int v = 0; v < n; ++v) {
    if (!c.usable[v]) continue;
    bool inside = true;
    const int* nb = c.neighbours(v);
    for (int e = 0; e < c.neighbourCount(v) && inside; ++e)
      inside = plan.block_of[nb[e]] == plan.block_of[v];
    if (!inside) continue;
    plan.core[v] = 1;
    auto& m = plan.members[plan.block_of[v]];
    plan.local[v] = static_cast<int>(m.size());
    m.push_back(v);
  }
  return plan;
}

// The working cloud of one block's core points, in their order; lists keep the core points of
// the block. Everything measured on the whole cloud (planes, reaches, sheets) is kept as it was.
PreparedCloud sliceOf(const PreparedCloud& c, const Plan& plan, int b) {
  const std::vector<int>& members = plan.members[b];
  const int m = static_cast<int>(members.size());
  PreparedCloud s;
  s.k = c.k;
  s.pos.resize(m);
  s.usable.assign(m, 1);
  s.surface_normals.resize(m);
  s.reach2.resize(m);
  s.sheet_gap.resize(m);
  s.knn.assign(static_cast<std::size_t>(m) * c.k, -1);
  s.knn_count.assign(m, 0);
  if (!c.normals.empty()) s.normals.resize(m);
  for (int i = 0; i < m; ++i) {
    const int v = members[i];
    s.pos[i] = c.pos[v];
    s.surface_normals[i] = c.surface_normals[v];
    s.reach2[i] = c.reach2[v];
    s.sheet_gap[i] = c.sheet_gap[v];
    if (!c.normals.empty()) s.normals[i] = c.normals[v];
    const int* nb = c.neighbours(v);
    int* dst = s.knn.data() + static_cast<std::size_t>(i) * c.k;
    for (int e = 0; e < c.neighbourCount(v); ++e)
      if (plan.core[nb[e]]) dst[s.knn_count[i]++] = plan.local[nb[e]];
  }
  for (const auto& [v, n] : c.sheet_planes)
    if (plan.core[v] && plan.block_of[v] == b) s.sheet_planes.emplace_back(plan.local[v], n);
  s.median_reach = c.median_reach;
  s.usable_count = static_cast<std::size_t>(m);
  s.spacing = c.spacing;
  s.centre = c.centre;
  s.has_outward_centre = c.has_outward_centre;
  s.outward_centre = c.outward_centre;
  s.has_viewpoint = c.has_viewpoint;
  s.viewpoint = c.viewpoint;
  if (!c.viewpoints.empty()) {
    s.viewpoints.resize(m);
    for (int i = 0; i < m; ++i) s.viewpoints[i] = c.viewpoints[members[i]];
  }
  return s;
}

// Union-find with the parity of each element relative to its root.
class ParityForest {
public:
  explicit ParityForest(int n) : parent_(n), parity_(n, 0), rank_(n, 0) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x, int& parity) const {
    parity = 0;
    while (parent_[x] != x) {
      parity ^= parity_[x];
      x = parent_[x];
    }
    return x;
  }
  /// Joins a and b so that their parities differ by `odd`; false when already joined.
  bool join(int a, int b, int odd) {
    int pa = 0, pb = 0;
    a = find(a, pa);
    b = find(b, pb);
    if (a == b) return false;
    if (rank_[a] < rank_[b]) std::swap(a, b);
    parent_[b] = a;
    parity_[b] = static_cast<char>(pa ^ pb ^ odd);
    if (rank_[a] == rank_[b]) ++rank_[a];
    return true;
  }

private:
  std::vector<int> parent_;
  std::vector<char> parity_;
  std::vector<int> rank_;
};

// orientAlike(): two patch vertices vote only if the step between them lies within 30 degrees
// of both their tangent planes; two patches are joined only on votes summing to at least
// kMinVote (a few pairs of points that agree), not on a stray pair across a gap.
constexpr float kSideBySide = 0.5f;
constexpr double kMinVote = 2.0;
// ... and on votes at least this share of the strongest either piece has.
constexpr double kWeakVote = 0.1;

// Each block orients its seeds on its own, so a patch may face inwards where its neighbour
// across the seam faces out, and growth could never join them. The points between blocks see
// the patches on either side within two steps of their lists: each such pair votes with the
// agreement of their vertex normals, the strongest votes decide (a maximum spanning forest, with
// parity), and every set of patches so joined faces the way most of its triangles face.
void orientAlike(const PreparedCloud& c, const Plan& plan, std::vector<Triangle>& tris,
                 const Parameters& params, GrowthObserver* observer) {
  const int n = static_cast<int>(c.pos.size());
  std::vector<int> patch;
  const int patches = labelComponents(tris, n, patch);
  std::vector<Eigen::Vector3f> normal(n, Eigen::Vector3f::Zero());
  for (const Triangle& t : tris) {
    const Eigen::Vector3d w = (c.pos[t[1]] - c.pos[t[0]]).cross(c.pos[t[2]] - c.pos[t[0]]);
    for (const int v : t) normal[v] += w.cast<float>();
  }
  if (patches < 2) return;
  std::vector<std::tuple<int, int, double>> votes;
  std::vector<std::pair<int, int>> seen; // (patch, vertex), first of each patch in a list
  for (int x = 0; x < n; ++x) {
    if (!c.usable[x] || plan.core[x]) continue;
    // The band is a list wide on either side of a border, so the pieces on both sides are in
    // reach of its points' lists only two steps out: x's list, and theirs.
    seen.clear();
    const auto look = [&](int v) {
      if (patch[v] < 0 || normal[v].squaredNorm() == 0) return;
      bool known = false;
      for (const auto& [p, w] : seen) known = known || p == patch[v];
      if (!known) seen.emplace_back(patch[v], v);
    };
    const int* nb = c.neighbours(x);
    for (int e = 0; e < c.neighbourCount(x); ++e) look(nb[e]);
    for (int e = 0; e < c.neighbourCount(x); ++e) {
      const int* second = c.neighbours(nb[e]);
      for (int f = 0; f < c.neighbourCount(nb[e]); ++f) look(second[f]);
    }
    for (std::size_t i = 0; i < seen.size(); ++i)
      for (std::size_t j = i + 1; j < seen.size(); ++j) {
        const Eigen::Vector3f na = normal[seen[i].second].normalized();
        const Eigen::Vector3f nb = normal[seen[j].second].normalized();
        const Eigen::Vector3f d = (c.pos[seen[j].second] - c.pos[seen[i].second]).cast<float>();
        // Only patches side by side on one surface: across a gap to a second sheet (a plate's
        // other face, a surface close by) the two face away from each other by right.
        if (c.acrossSheets(seen[i].second, seen[j].second) ||
            std::abs(d.dot(na)) > kSideBySide * d.norm() ||
            std::abs(d.dot(nb)) > kSideBySide * d.norm())
          continue;
        const double agree = na.dot(nb);
        votes.emplace_back(std::min(seen[i].first, seen[j].first),
                           std::max(seen[i].first, seen[j].first), agree);
      }
  }
  // Summed per pair of patches, strongest first (ties by the patches, so the order is fixed).
  std::sort(votes.begin(), votes.end());
  std::vector<std::tuple<double, int, int, char>> ranked; // (-|sum|, a, b, disagree)
  for (std::size_t i = 0; i < votes.size();) {
    double sum = 0;
    std::size_t j = i;
    for (; j < votes.size() && std::get<0>(votes[j]) == std::get<0>(votes[i]) &&
           std::get<1>(votes[j]) == std::get<1>(votes[i]);
         ++j)
      sum += std::get<2>(votes[j]);
    if (std::abs(sum) >= kMinVote)
      ranked.emplace_back(-std::abs(sum), std::get<0>(votes[i]), std::get<1>(votes[i]),
                          static_cast<char>(sum < 0));
    i = j;
  }
  std::sort(ranked.begin(), ranked.end());
  // A pair far weaker than what either piece shares with its other neighbours is a stray one
  // (pieces on two surfaces close by, whose lists reach across): it joins nothing.
  std::vector<double> strongest(patches, 0.0);
  for (const auto& [weight, a, b, flip] : ranked) {
    strongest[a] = std::max(strongest[a], -weight);
    strongest[b] = std::max(strongest[b], -weight);
  }
  ParityForest forest(patches);
  for (const auto& [weight, a, b, flip] : ranked)
    if (-weight >= kWeakVote * std::min(strongest[a], strongest[b])) forest.join(a, b, flip);
  // Each set of patches faces the way most of its triangles do: every block oriented its own
  // seeds, and one of them facing in (a seed on a noise spike, a block whose growth stepped to
  // a plate's other face) must not turn the rest over with it. On a tie the set's first patch
  // keeps its way.
  std::vector<long long> size(patches, 0), balance(patches, 0);
  std::vector<int> first(patches, -1); // parity of the lowest patch of each set
  for (const Triangle& t : tris) ++size[patch[t[0]]];
  for (int p = 0; p < patches; ++p) {
    int parity = 0;
    const int root = forest.find(p, parity);
    balance[root] += parity ? -size[p] : size[p];
    if (first[root] < 0) first[root] = parity;
  }
  std::vector<char> flip(patches, 0);
  for (int p = 0; p < patches; ++p) {
    int parity = 0;
    const int root = forest.find(p, parity);
    const int keep = balance[root] != 0 ? (balance[root] < 0 ? 1 : 0) : first[root];
    flip[p] = static_cast<char>(parity != keep);
  }
  // Input normals, where a patch's vertices have them, outrank the votes, as they outrank
  // everything else a seed is oriented by (§2).
  if (params.use_input_normals && !c.normals.empty()) {
    std::vector<double> along(patches, 0.0);
    for (int v = 0; v < n; ++v)
      if (patch[v] >= 0) along[patch[v]] += c.normals[v].dot(normal[v].cast<double>());
    for (int p = 0; p < patches; ++p)
      if (along[p] != 0) flip[p] = static_cast<char>(along[p] < 0);
  }
  // A scan's sensors outrank even the normals, as they do at the seeds (§2, §6): a patch turned
  // away from them would meet its neighbours with triangles the back-face rule refuses.
  if (c.hasSensors()) {
    std::vector<double> toward(patches, 0.0);
    for (const Triangle& t : tris) toward[patch[t[0]]] += c.sensorVote(t[0], t[1], t[2]);
    for (int p = 0; p < patches; ++p)
      if (toward[p] != 0) flip[p] = static_cast<char>(toward[p] < 0);
  }
  for (Triangle& t : tris)
    if (flip[patch[t[0]]]) {
      if (observer) observer->removed(t);
      std::swap(t[1], t[2]);
      if (observer) observer->triangle(t, -1, -1);
    }
}

// While the other threads grow their last blocks, the calling thread reports this often (ms).
constexpr int kWaitReport = 50;

// Cells of two neighbourhood radii, in which triangles of two blocks may meet.
constexpr double kContestCell = 2.0;
// Triangles whose box spans more cells than this (outliers' long edges) are tested outright.
constexpr double kMaxContestCells = 64;
// Cell indices kept, each way: 21 bits an axis in the key.
constexpr double kCellRange = (1 << 20) - 1;
// The relative margin of IntegrityChecker::fits (integrity.cpp: 10 kTol).
constexpr double kContestPad = 1e-8;

std::vector<char> contested(const PreparedCloud& c, const std::vector<Triangle>& tris,
                            const std::vector<int>& block_of_triangle) {
  const double cell = kContestCell * std::max(1.0, c.median_reach);
  // 21 bits an axis; cells beyond that (far outliers) share keys, which only tests more.
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    const auto bits = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)); };
    return bits(x) << 42 | bits(y) << 21 | bits(z);
  };
  std::vector<char> out(tris.size(), 0);
  // Calls f(cell key) for every cell of triangle t's box; false when there are too many.
  const auto cells = [&](const Triangle& t, auto&& f) {
    Eigen::Vector3d lo = c.pos[t[0]].cwiseMin(c.pos[t[1]]).cwiseMin(c.pos[t[2]]);
    Eigen::Vector3d hi = c.pos[t[0]].cwiseMax(c.pos[t[1]]).cwiseMax(c.pos[t[2]]);
    // Padded as IntegrityChecker::fits pads its queries: triangles that nearly touch conflict.
    const Eigen::Vector3d pad =
        Eigen::Vector3d::Constant(kContestPad * ((hi - lo).norm() + 1e-300));
    lo -= pad;
    hi += pad;
    // In doubles, and clamped before any cast: a far outlier's cells would overflow.
    double span = 1;
    std::int64_t a[3], b[3];
    for (int d = 0; d < 3; ++d) {
      const double fa = std::floor(lo[d] / cell), fb = std::floor(hi[d] / cell);
      span *= fb - fa + 1;
      a[d] = static_cast<std::int64_t>(std::clamp(fa, -kCellRange, kCellRange));
      b[d] = static_cast<std::int64_t>(std::clamp(fb, -kCellRange, kCellRange));
    }
    if (!(span <= kMaxContestCells)) return false;
    for (std::int64_t x = a[0]; x <= b[0]; ++x)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t z = a[2]; z <= b[2]; ++z) f(key(x, y, z));
    return true;
  };
  std::vector<std::pair<std::uint64_t, int>> owners;
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (!cells(tris[t], [&](std::uint64_t k) { owners.emplace_back(k, block_of_triangle[t]); }))
      out[t] = 1;
  std::sort(owners.begin(), owners.end());
  owners.erase(std::unique(owners.begin(), owners.end()), owners.end());
  std::vector<std::uint64_t> shared;
  for (std::size_t i = 1; i < owners.size(); ++i)
    if (owners[i].first == owners[i - 1].first &&
        (shared.empty() || shared.back() != owners[i].first))
      shared.push_back(owners[i].first);
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (!out[t])
      cells(tris[t], [&](std::uint64_t k) {
        out[t] = out[t] || std::binary_search(shared.begin(), shared.end(), k);
      });
  return out;
}

} // namespace

std::vector<int> planBlocks(const PreparedCloud& cloud, int block_points) {
  const int n = static_cast<int>(cloud.pos.size());
  const std::size_t usable = cloud.usable_count;
  const std::size_t size = static_cast<std::size_t>(std::max(block_points, 1));
  const std::size_t blocks =
      block_points > 0 ? std::max<std::size_t>(1, (usable + size / 2) / size) : 1;
  std::vector<int> starts{0};
  std::size_t seen = 0, next = 1;
  for (int v = 0; v < n && next < blocks; ++v) {
    seen += cloud.usable[v];
    if (seen * blocks >= next * usable) {
      starts.push_back(v + 1);
      ++next;
    }
  }
  starts.push_back(n);
  return starts;
}

BlockMeshes growBlocks(const PreparedCloud& cloud, const std::vector<int>& starts,
                       const Parameters& params, const EngineCallbacks& callbacks) {
  const Plan plan = corePoints(cloud, starts);
  const int blocks = static_cast<int>(plan.members.size());
  std::vector<std::vector<Triangle>> meshes(blocks);
  std::atomic<bool> cancel{false};
  std::vector<std::atomic<std::size_t>> used(blocks), made(blocks);
  for (int b = 0; b < blocks; ++b) used[b] = made[b] = 0;
  // Only the calling thread may call the user's callback (types.h): the others publish their
  // counts, and it passes the sums on, between its own blocks and while it waits for theirs.
  const auto report = [&](const char* stage) {
    if (!callbacks.progress || cancel) return;
    Progress all;
    all.stage = stage;
    for (int a = 0; a < blocks; ++a) {
      all.done += used[a];
      all.triangles += made[a];
    }
    all.total = cloud.usable_count;
    if (!callbacks.progress(all)) cancel = true;
  };
  const auto grow = [&](int b, bool caller) {
    if (cancel) return;
    const PreparedCloud slice = sliceOf(cloud, plan, b);
    EngineCallbacks local;
    std::unique_ptr<IndexMappingObserver<std::vector<int>>> mapped;
    if (callbacks.observer) {
      mapped = std::make_unique<IndexMappingObserver<std::vector<int>>>(*callbacks.observer,
                                                                        plan.members[b]);
      local.observer = mapped.get();
    }
    local.progress = [&, b, caller](const Progress& p) {
      used[b] = p.done;
      made[b] = p.triangles;
      if (caller) report(p.stage);
      return !cancel;
    };
    Grower g(slice, params, local);
    if (g.reportProgress("growth")) g.run();
    const auto& tris = g.mesh().triangles();
    auto& out = meshes[b];
    for (std::size_t t = 0; t < tris.size(); ++t)
      if (g.mesh().alive(static_cast<int>(t)))
        out.push_back({plan.members[b][tris[t][0]], plan.members[b][tris[t][1]],
                       plan.members[b][tris[t][2]]});
  };
  // Blocks are taken in turn from a shared counter; an exception (out of memory, a throwing
  // callback) may not leave the parallel region, so the first is kept, stops every block, and
  // is thrown again afterwards.
  std::atomic<int> next{0}, finished{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto work = [&](bool caller) {
    for (int b; (b = next++) < blocks;) {
      try {
        grow(b, caller);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        cancel = true;
      }
      ++finished;
    }
  };
  if (callbacks.observer) {
    work(true); // the observer sees the blocks in turn, on this thread
  } else {
#ifdef _OPENMP
#pragma omp parallel
#endif
    {
      bool caller = true;
#ifdef _OPENMP
      caller = omp_get_thread_num() == 0;
#endif
      work(caller);
      // The calling thread keeps reporting (and listening for a cancel) until all are done.
      while (caller && finished < blocks) {
        std::this_thread::sleep_for(std::chrono::milliseconds(kWaitReport));
        try {
          report("growth");
        } catch (...) {
          const std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure) failure = std::current_exception();
          cancel = true;
        }
      }
    }
  }
  if (failure) std::rethrow_exception(failure);

  BlockMeshes out;
  out.cancelled = cancel;
  std::size_t total = 0;
  for (const auto& m : meshes) total += m.size();
  out.triangles.reserve(total);
  std::vector<int> block_of_triangle;
  block_of_triangle.reserve(total);
  for (int b = 0; b < blocks; ++b) {
    out.triangles.insert(out.triangles.end(), meshes[b].begin(), meshes[b].end());
    block_of_triangle.insert(block_of_triangle.end(), meshes[b].size(), b);
    meshes[b] = std::vector<Triangle>();
  }
  orientAlike(cloud, plan, out.triangles, params, callbacks.observer);
  out.contested = contested(cloud, out.triangles, block_of_triangle);
  return out;
}

void dropTriangles(BlockMeshes& mesh, const std::vector<int>& drop, int vertex_count,
                   GrowthObserver* observer) {
  std::vector<char> gone(mesh.triangles.size(), 0);
  for (const int t : drop) gone[t] = 1;
  // Dropping can leave a vertex with two fans; the smaller ones go, until none is left.
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> first(vertex_count + 1, 0), at;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      if (!gone[t])
        for (const int v : mesh.triangles[t]) ++first[v + 1];
    std::partial_sum(first.begin(), first.end(), first.begin());
    at.resize(first.back());
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      if (!gone[t])
        for (const int v : mesh.triangles[t]) at[fill[v]++] = static_cast<int>(t);
    std::vector<int> fan;
    for (int v = 0; v < vertex_count; ++v) {
      const int begin = first[v], end = first[v + 1];
      if (end - begin < 2) continue;
      // Fans: triangles at v joined when they share a second vertex.
      fan.assign(end - begin, 0);
      std::iota(fan.begin(), fan.end(), 0);
      for (int i = begin; i < end; ++i)
        for (int j = i + 1; j < end; ++j) {
          int shared = 0;
          for (const int x : mesh.triangles[at[i]])
            shared +=
                x != v && std::count(mesh.triangles[at[j]].begin(), mesh.triangles[at[j]].end(), x);
          if (shared > 0) {
            const int a = findRoot(fan, i - begin), b = findRoot(fan, j - begin);
            if (a != b) fan[std::max(a, b)] = std::min(a, b);
          }
        }
      std::vector<int> size(end - begin, 0);
      for (int i = 0; i < end - begin; ++i) ++size[findRoot(fan, i)];
      int keep = 0;
      for (int i = 0; i < end - begin; ++i)
        if (size[i] > size[keep]) keep = i;
      for (int i = 0; i < end - begin; ++i)
        if (findRoot(fan, i) != keep && !gone[at[begin + i]]) {
          gone[at[begin + i]] = 1;
          changed = true;
        }
    }
  }
  std::size_t kept = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (gone[t]) {
      if (observer) observer->removed(mesh.triangles[t]);
      continue;
    }
    mesh.triangles[kept] = mesh.triangles[t];
    mesh.contested[kept] = mesh.contested[t];
    ++kept;
  }
  mesh.triangles.resize(kept);
  mesh.contested.resize(kept);
}

} // namespace detail
} // namespace pcl_ipd
