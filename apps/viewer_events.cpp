#include "viewer_events.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace pcl_ipd_viewer {

// --- recording ----------------------------------------------------------------------------------

void Recorder::seed(int component, const std::array<int, 3>& triangle) {
  Event e;
  e.type = EventType::Seed;
  e.tri = triangle;
  e.value = component;
  out_.events.push_back(e);
}

void Recorder::triangle(const std::array<int, 3>& triangle, int from, int to) {
  Event e;
  e.type = EventType::Triangle;
  e.tri = triangle;
  e.from = from;
  e.to = to;
  out_.events.push_back(e);
}

void Recorder::removed(const std::array<int, 3>& triangle) {
  Event e;
  e.type = EventType::Removed;
  e.tri = triangle;
  out_.events.push_back(e);
  ++out_.removed;
}

void Recorder::edge(int from, int to, const std::vector<int>& ranked, int chosen) {
  Event e;
  e.type = EventType::Edge;
  e.from = from;
  e.to = to;
  e.value = chosen;
  e.ranked = static_cast<std::uint32_t>(ranked.size());
  e.first = static_cast<std::uint32_t>(out_.candidates.size());
  for (std::size_t r = 0; r < ranked.size(); ++r)
    if (ranked[r] == chosen) {
      e.chosen_rank = static_cast<int>(r);
      break;
    }
  const std::size_t keep = std::min(ranked.size(), max_candidates_);
  out_.candidates.insert(out_.candidates.end(), ranked.begin(), ranked.begin() + keep);
  // The chosen one is always shown, also when it ranked below the cap.
  if (e.chosen_rank >= static_cast<int>(keep)) out_.candidates.push_back(chosen);
  e.stored = static_cast<std::uint32_t>(out_.candidates.size() - e.first);
  out_.events.push_back(e);
}

void Recorder::boundary(int from, int to) {
  Event e;
  e.type = EventType::Boundary;
  e.from = from;
  e.to = to;
  out_.events.push_back(e);
}

void Recorder::componentDone(int component) {
  Event e;
  e.type = EventType::ComponentDone;
  e.value = component;
  out_.events.push_back(e);
}

float minAngleDegrees(const std::array<float, 3>& a, const std::array<float, 3>& b,
                      const std::array<float, 3>& c) {
  const std::array<const std::array<float, 3>*, 3> p{{&a, &b, &c}};
  double smallest = 180.0;
  for (int k = 0; k < 3; ++k) {
    const auto& o = *p[k];
    const auto& u = *p[(k + 1) % 3];
    const auto& v = *p[(k + 2) % 3];
    double du[3], dv[3];
    for (int d = 0; d < 3; ++d) {
      du[d] = static_cast<double>(u[d]) - o[d];
      dv[d] = static_cast<double>(v[d]) - o[d];
    }
    const double cross[3] = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2],
                             du[0] * dv[1] - du[1] * dv[0]};
    const double dot = du[0] * dv[0] + du[1] * dv[1] + du[2] * dv[2];
    const double sine = std::sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
    if (!(sine > 0.0)) return 0.0f; // degenerate (or non-finite) corner
    smallest = std::min(smallest, std::atan2(sine, dot) * 180.0 / M_PI);
  }
  return static_cast<float>(smallest);
}

namespace {

bool validTriangle(const Tri& t, std::size_t n) {
  for (int v : t)
    if (v < 0 || static_cast<std::size_t>(v) >= n) return false;
  return t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

Tri sorted(Tri t) {
  std::sort(t.begin(), t.end());
  return t;
}

} // namespace

void Recording::finish(const std::vector<std::array<float, 3>>& positions) {
  const std::size_t n = positions.size();
  triangles.clear();
  std::vector<int> vertex_component(n, -1);
  const bool match_removals = removed > 0;
  std::map<Tri, std::vector<std::uint32_t>> alive; // only when there are removals to match
  int seeds = 0;
  for (Event& e : events) {
    if (e.type == EventType::Triangle) {
      TriangleInfo info{e.tri, 0, 0.0f};
      const bool valid = validTriangle(e.tri, n);
      int c = e.value;
      if (c < 0 && valid) {
        if (e.from >= 0 && static_cast<std::size_t>(e.from) < n) c = vertex_component[e.from];
        for (int k = 0; k < 3 && c < 0; ++k) c = vertex_component[e.tri[k]];
      }
      // A seed triangle comes just before its seed() event, which fixes its component.
      info.component = c >= 0 ? c : seeds;
      if (valid) {
        for (int v : e.tri)
          if (vertex_component[v] < 0) vertex_component[v] = info.component;
        info.min_angle =
            minAngleDegrees(positions[e.tri[0]], positions[e.tri[1]], positions[e.tri[2]]);
      }
      e.first = static_cast<std::uint32_t>(triangles.size());
      if (match_removals) alive[sorted(e.tri)].push_back(e.first);
      triangles.push_back(info);
      components = std::max(components, info.component + 1);
    } else if (e.type == EventType::Seed) {
      seeds = std::max(seeds, e.value + 1);
      components = std::max(components, seeds);
      if (!triangles.empty() && triangles.back().tri == e.tri) {
        triangles.back().component = e.value;
        if (validTriangle(e.tri, n))
          for (int v : e.tri) vertex_component[v] = e.value;
      }
    } else if (e.type == EventType::Removed) {
      e.value = -1;
      const auto it = alive.find(sorted(e.tri));
      if (it != alive.end() && !it->second.empty()) {
        e.value = static_cast<int>(it->second.back());
        it->second.pop_back();
      }
    }
  }
}

Recording recordingFromFaces(const std::vector<std::vector<int>>& faces, std::size_t point_count,
                             const std::vector<std::array<float, 3>>& positions) {
  // Components through shared vertices (union-find with path halving).
  std::vector<int> parent(point_count);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  const auto valid = [&](int v) { return v >= 0 && static_cast<std::size_t>(v) < point_count; };
  for (const auto& f : faces) {
    if (f.size() < 3 || !std::all_of(f.begin(), f.end(), valid)) continue;
    for (std::size_t k = 1; k < f.size(); ++k) parent[find(f[k])] = find(f[0]);
  }
  Recording rec;
  std::vector<int> component_of_root(point_count, -1);
  for (const auto& f : faces) {
    if (f.size() < 3 || !std::all_of(f.begin(), f.end(), valid)) continue;
    int& c = component_of_root[find(f[0])];
    if (c < 0) c = rec.components++;
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {
      Event e;
      e.type = EventType::Triangle;
      e.tri = {f[0], f[k], f[k + 1]};
      e.value = c;
      rec.events.push_back(e);
    }
  }
  const int components = rec.components;
  rec.finish(positions);
  rec.components = components;
  return rec;
}

// --- boundary loops -----------------------------------------------------------------------------

BoundaryLoops boundaryLoops(const std::vector<Tri>& triangles) {
  BoundaryLoops out;
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(triangles.size() * 2);
  int max_vertex = -1;
  for (const Tri& t : triangles)
    for (int k = 0; k < 3; ++k) {
      ++uses[Replay::key(t[k], t[(k + 1) % 3])];
      max_vertex = std::max(max_vertex, t[k]);
    }
  // Boundary edges with the direction their triangle gives them.
  std::vector<std::array<int, 2>> edges;
  for (const Tri& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (uses[Replay::key(a, b)] == 1) edges.push_back({a, b});
    }
  for (const auto& [k, count] : uses)
    if (count > 2) ++out.nonmanifold_edges;
  out.boundary_edges = edges.size();
  if (edges.empty()) return out;

  std::vector<std::vector<int>> at(static_cast<std::size_t>(max_vertex) + 1);
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    at[edges[e][0]].push_back(e);
    at[edges[e][1]].push_back(e);
  }
  std::vector<char> done(edges.size(), 0);
  for (std::size_t start = 0; start < edges.size(); ++start) {
    if (done[start]) continue;
    done[start] = 1;
    std::vector<int> loop{edges[start][0]};
    const int first = edges[start][0];
    int cur = edges[start][1];
    while (cur != first) {
      // Prefer the edge leaving `cur` along the orientation; any unused one otherwise.
      int next = -1;
      for (int e : at[cur])
        if (!done[e] && (next < 0 || edges[e][0] == cur)) {
          next = e;
          if (edges[e][0] == cur) break;
        }
      if (next < 0) break; // open chain: only on inconsistent input
      done[next] = 1;
      loop.push_back(cur);
      cur = edges[next][0] == cur ? edges[next][1] : edges[next][0];
    }
    out.loops.push_back(std::move(loop));
  }
  return out;
}

std::vector<Tri> finalMesh(const Recording& recording, std::size_t point_count) {
  Replay r(recording, point_count);
  r.applyAll();
  std::vector<Tri> out;
  out.reserve(r.triangles());
  for (std::size_t n = 0; n < recording.triangles.size(); ++n)
    if (r.alive(n)) out.push_back(recording.triangles[n].tri);
  return out;
}

std::string describeEdge(const Event& e) {
  std::string s = "edge " + std::to_string(e.from) + " -> " + std::to_string(e.to) + ": " +
                  std::to_string(e.ranked) + (e.ranked == 1 ? " candidate" : " candidates");
  if (e.stored < e.ranked) s += " (best " + std::to_string(e.stored) + " shown)";
  if (e.value >= 0)
    s +=
        ", took #" + std::to_string(e.chosen_rank + 1) + " (point " + std::to_string(e.value) + ")";
  else
    s += ", none fits: boundary edge";
  return s;
}

// --- replay -------------------------------------------------------------------------------------

std::uint64_t Replay::key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

Replay::Replay(const Recording& recording, std::size_t point_count)
    : rec_(recording), point_count_(point_count) {
  reset();
}

void Replay::reset() {
  next_ = 0;
  triangle_events_ = 0;
  alive_ = 0;
  used_ = 0;
  components_ = 0;
  last_edge_ = -1;
  alive_flags_.assign(rec_.triangles.size(), 0);
  vertex_use_.assign(point_count_, 0);
  edge_faces_.clear();
  front_.clear();
  boundary_.clear();
  removals_.clear();
  edges_changed = true;
  points_changed = true;
}

void Replay::applyTriangles(std::size_t count) {
  while (!finished()) {
    const Event& e = rec_.events[next_];
    // Stop in front of the Triangle event past `count`: the events that follow triangle number
    // `count` (its edge, boundary edges found meanwhile) belong to its state.
    if (e.type == EventType::Triangle && triangle_events_ >= count) break;
    apply(e);
    ++next_;
  }
}

void Replay::step() {
  while (!finished()) {
    const Event& e = rec_.events[next_];
    apply(e);
    ++next_;
    if (e.type != EventType::Edge) continue;
    if (!finished()) {
      const Event& b = rec_.events[next_];
      if (b.type == EventType::Boundary && b.from == e.from && b.to == e.to) {
        apply(b);
        ++next_;
      }
    }
    return;
  }
}

void Replay::applyAll() {
  while (!finished()) apply(rec_.events[next_++]);
}

std::vector<std::size_t> Replay::takeRemovals() {
  std::vector<std::size_t> out;
  out.swap(removals_);
  return out;
}

void Replay::apply(const Event& e) {
  switch (e.type) {
  case EventType::Triangle: {
    const std::size_t number = e.first;
    ++triangle_events_;
    last_edge_ = -1;
    if (number < rec_.triangles.size()) {
      components_ = std::max(components_, rec_.triangles[number].component + 1);
      if (validTriangle(e.tri, point_count_)) addTriangle(e.tri, number);
    }
    break;
  }
  case EventType::Removed:
    if (e.value >= 0 && static_cast<std::size_t>(e.value) < alive_flags_.size() &&
        alive_flags_[e.value])
      removeTriangle(rec_.triangles[e.value].tri, static_cast<std::size_t>(e.value));
    break;
  case EventType::Edge:
    last_edge_ = static_cast<long>(&e - rec_.events.data());
    break;
  case EventType::Boundary: {
    const std::uint64_t k = key(e.from, e.to);
    const auto it = edge_faces_.find(k);
    if (it != edge_faces_.end() && it->second == 1) {
      front_.erase(k);
      boundary_.insert(k);
      edges_changed = true;
    }
    break;
  }
  case EventType::Seed:
    components_ = std::max(components_, e.value + 1);
    break;
  case EventType::ComponentDone:
    break;
  }
}

void Replay::addTriangle(const Tri& t, std::size_t number) {
  alive_flags_[number] = 1;
  ++alive_;
  for (int v : t)
    if (vertex_use_[v]++ == 0) ++used_;
  for (int k = 0; k < 3; ++k) touchEdge(t[k], t[(k + 1) % 3], +1);
  points_changed = true;
}

void Replay::removeTriangle(const Tri& t, std::size_t number) {
  alive_flags_[number] = 0;
  --alive_;
  for (int v : t)
    if (--vertex_use_[v] == 0) --used_;
  for (int k = 0; k < 3; ++k) touchEdge(t[k], t[(k + 1) % 3], -1);
  removals_.push_back(number);
  points_changed = true;
}

void Replay::touchEdge(int a, int b, int delta) {
  const std::uint64_t k = key(a, b);
  int& count = edge_faces_[k];
  count += delta;
  boundary_.erase(k);
  if (count == 1)
    front_.insert(k);
  else
    front_.erase(k);
  if (count <= 0) edge_faces_.erase(k);
  edges_changed = true;
}

} // namespace pcl_ipd_viewer
