/// \file record_check.cpp
/// \brief Checks pcl_ipd_viewer's event recording against the mesh, and times what recording
/// costs: reconstruct() without an observer vs with the viewer's Recorder (median of N runs).
///
/// Usage: viewer_record_check cloud.{pcd,ply} [runs]   (exit 0: every check passed)

#include "cli_support.h"
#include "viewer_events.h"

#include <pcl_ipd/improved_ipd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <vector>

using namespace pcl_ipd_viewer;

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}

// An observer that lives on the caller's stack, which outlives the run: held, not owned.
std::shared_ptr<pcl_ipd::GrowthObserver> borrowed(pcl_ipd::GrowthObserver& o) {
  return std::shared_ptr<pcl_ipd::GrowthObserver>(std::shared_ptr<void>(), &o);
}

template <typename PointT>
double reconstruct(const typename pcl::PointCloud<PointT>::ConstPtr& cloud,
                   const std::shared_ptr<pcl_ipd::GrowthObserver>& observer,
                   std::vector<pcl::Vertices>& polygons, std::size_t* loops = nullptr) {
  pcl::ImprovedIPD<PointT> ipd;
  ipd.setInputCloud(cloud);
  ipd.setGrowthObserver(observer);
  polygons.clear();
  const auto start = std::chrono::steady_clock::now();
  ipd.reconstruct(polygons);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (loops) *loops = ipd.getBoundaryLoops().size();
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

bool sameEvents(const Recording& a, const Recording& b) {
  if (a.events.size() != b.events.size() || a.candidates != b.candidates) return false;
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    const Event &x = a.events[i], &y = b.events[i];
    if (x.type != y.type || x.tri != y.tri || x.from != y.from || x.to != y.to ||
        x.value != y.value || x.ranked != y.ranked || x.chosen_rank != y.chosen_rank)
      return false;
  }
  return true;
}

template <typename PointT>
void run(const typename pcl::PointCloud<PointT>::ConstPtr& cloud,
         const std::vector<std::array<float, 3>>& positions, int runs) {
  std::vector<pcl::Vertices> polygons;
  std::vector<double> plain, empty, recorded;
  pcl_ipd::GrowthObserver does_nothing; // what the library's event delivery alone costs
  Recording rec, again;
  std::size_t library_loops = 0;
  for (int r = 0; r < runs; ++r) {
    plain.push_back(reconstruct<PointT>(cloud, nullptr, polygons));
    empty.push_back(reconstruct<PointT>(cloud, borrowed(does_nothing), polygons));
    Recording fresh;
    Recorder recorder(fresh, 16);
    recorded.push_back(reconstruct<PointT>(cloud, borrowed(recorder), polygons, &library_loops));
    if (r == 0)
      rec = std::move(fresh);
    else if (r == 1)
      again = std::move(fresh);
  }
  const double a = median(plain), e = median(empty), b = median(recorded);
  const auto pct = [a](double x) { return a > 0 ? 100.0 * (x - a) / a : 0.0; };
  std::printf("reconstruct (median of %d): no observer %.4f s, empty observer %.4f s (%+.1f %%), "
              "recorder %.4f s (%+.1f %%)\n",
              runs, a, e, pct(e), b, pct(b));
  std::printf("recorded %zu events, %zu candidates, %zu removals, %.1f MB\n", rec.events.size(),
              rec.candidates.size(), rec.removed,
              (rec.events.size() * sizeof(Event) + rec.candidates.size() * sizeof(int)) / 1e6);
  if (runs > 1) check(sameEvents(rec, again), "two runs record the same event stream");

  rec.finish(positions);
  Replay replay(rec, positions.size());
  replay.applyAll();
  std::vector<Tri> alive;
  for (std::size_t n = 0; n < rec.triangles.size(); ++n)
    if (replay.alive(n)) alive.push_back(rec.triangles[n].tri);
  std::vector<Tri> out;
  for (const auto& p : polygons)
    out.push_back({{static_cast<int>(p.vertices[0]), static_cast<int>(p.vertices[1]),
                    static_cast<int>(p.vertices[2])}});
  check(replay.triangles() == polygons.size(),
        "replay ends with the mesh's " + std::to_string(polygons.size()) + " triangles (got " +
            std::to_string(replay.triangles()) + ")");
  // Same triangles with the same orientation (cyclic rotations allowed) ...
  auto canonical = [](Tri t) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  std::multiset<Tri> x, y;
  for (const Tri& t : alive) x.insert(canonical(t));
  for (const Tri& t : out) y.insert(canonical(t));
  check(x == y, "replayed triangles equal the output, orientation included");
  // ... and, without removals, in the output's order.
  if (rec.removed == 0) check(alive == out, "replayed triangles come in the output's order");

  std::set<int> used;
  for (const Tri& t : out) used.insert(t.begin(), t.end());
  check(replay.pointsUsed() == used.size(), "replay counts the points the mesh uses");
  // Every open edge of the mesh is a boundary edge reported by boundary(), or else an edge left
  // on the front. The library leaves edges unreported where the last hole filling stopped
  // half-way (its ear triangles come without edge()/boundary() events): say so, do not fail.
  const BoundaryLoops loops = boundaryLoops(alive);
  check(replay.boundarySize() + replay.frontSize() == loops.boundary_edges,
        "open edges after the replay (" + std::to_string(replay.boundarySize()) + " reported + " +
            std::to_string(replay.frontSize()) + " on the front) are the mesh's boundary edges (" +
            std::to_string(loops.boundary_edges) + ")");
  if (replay.frontSize() > 0)
    std::printf("note %zu open edge(s) never reported by boundary():\n", replay.frontSize());
  // Tell which events touched the edges left over.
  std::size_t shown = 0;
  for (const std::uint64_t k : replay.front()) {
    if (++shown > 4) break;
    const int a = Replay::keyA(k), b = Replay::keyB(k);
    std::printf("     open edge %d-%d, events on it:\n", a, b);
    for (std::size_t i = 0; i < rec.events.size(); ++i) {
      const Event& e = rec.events[i];
      const auto has = [&](int v) {
        return std::find(e.tri.begin(), e.tri.end(), v) != e.tri.end() || e.from == v || e.to == v;
      };
      if (!has(a) || !has(b)) continue;
      static const char* const names[] = {"seed", "triangle", "removed",
                                          "edge", "boundary", "done"};
      std::printf("       #%zu %s tri %d %d %d from %d to %d value %d\n", i,
                  names[static_cast<int>(e.type)], e.tri[0], e.tri[1], e.tri[2], e.from, e.to,
                  e.value);
    }
  }
  check(loops.loops.size() == library_loops,
        "boundary loops from the faces (" + std::to_string(loops.loops.size()) +
            ") match the library's (" + std::to_string(library_loops) + ")");
  std::size_t seeds = 0;
  for (const Event& e : rec.events) seeds += e.type == EventType::Seed;
  check(static_cast<int>(seeds) == replay.components(), "one seed per component");

  // Replaying in steps lands on the same state as replaying at once.
  Replay stepped(rec, positions.size());
  std::size_t steps = 0;
  while (!stepped.finished()) {
    stepped.step();
    ++steps;
  }
  check(stepped.triangles() == replay.triangles() && stepped.frontSize() == replay.frontSize() &&
            stepped.boundarySize() == replay.boundarySize(),
        "stepping edge by edge (" + std::to_string(steps) + " steps) ends in the same mesh");
  stepped.reset();
  stepped.applyTriangles(rec.triangles.size() / 2);
  check(stepped.triangleEvents() == rec.triangles.size() / 2 && !stepped.finished(),
        "half the replay applies half the triangle events");
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s cloud.{pcd,ply} [runs]\n", argv[0]);
    return 2;
  }
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  pcl::PCLPointCloud2 blob;
  if (const std::string problem = pcl_ipd_cli::loadCloud(argv[1], blob); !problem.empty()) {
    std::fprintf(stderr, "%s\n", problem.c_str());
    return 2;
  }
  const pcl_ipd_cli::FieldLayout layout = pcl_ipd_cli::findFields(blob);
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl_ipd_cli::toPointCloud(blob, layout, *xyz);
  std::vector<std::array<float, 3>> positions;
  for (const auto& p : xyz->points) positions.push_back({{p.x, p.y, p.z}});
  std::printf("%s: %zu points%s\n", argv[1], positions.size(),
              layout.hasNormals() ? " with normals" : "");
  if (layout.hasNormals()) {
    pcl::PointCloud<pcl::PointNormal>::Ptr pn(new pcl::PointCloud<pcl::PointNormal>);
    pcl_ipd_cli::toPointCloud(blob, layout, *pn);
    run<pcl::PointNormal>(pn, positions, runs);
  } else {
    run<pcl::PointXYZ>(xyz, positions, runs);
  }
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
