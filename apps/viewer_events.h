#pragma once
/// \file viewer_events.h
/// \brief pcl_ipd_viewer without VTK: the growth event stream recorded during a run, its replay
/// state (mesh so far, front, boundary edges, counters) and boundary loops of a face list.
///
/// The viewer runs the reconstruction first with a Recorder attached (cheap: it appends to two
/// vectors), then replays the recording at any speed, from any point, as often as asked. Nothing
/// here touches VTK or threads.

#include <pcl_ipd/engine/types.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace pcl_ipd_viewer {

using Tri = std::array<int, 3>;

enum class EventType : std::uint8_t { Seed, Triangle, Removed, Edge, Boundary, ComponentDone };

/// One growth event, all indices into the input cloud.
struct Event {
  EventType type = EventType::Triangle;
  Tri tri{{-1, -1, -1}}; ///< Seed, Triangle, Removed
  int from = -1;         ///< Triangle: the active edge it grew from (-1 for seeds); Edge, Boundary
  int to = -1;
  int value = -1; ///< Edge: the chosen candidate or -1; Seed, ComponentDone: the component;
                  ///< Triangle: its component when known up front (meshes read from a file);
                  ///< Removed: the Triangle event it undoes, by number (set by finish())
  std::uint32_t first = 0;  ///< Edge: first stored candidate in Recording::candidates;
                            ///< Triangle: its number among the Triangle events (finish())
  std::uint32_t stored = 0; ///< Edge: candidates stored (best first, at most the recorder's cap)
  std::uint32_t ranked = 0; ///< Edge: how many candidates the edge had
  int chosen_rank = -1;     ///< Edge: rank of the chosen candidate, -1 when none was taken
};

/// What the viewer needs to know about the n-th Triangle event, fixed when the recording ends.
struct TriangleInfo {
  Tri tri;
  int component = 0;
  float min_angle = 0; ///< smallest corner angle, degrees
};

struct Recording {
  std::vector<Event> events;
  std::vector<int> candidates;         ///< ranked candidates of the Edge events, back to back
  std::vector<TriangleInfo> triangles; ///< one per Triangle event, in event order (finish())
  std::size_t removed = 0;             ///< Removed events
  int components = 0;                  ///< Seed events (or components of a file mesh)

  /// Fills `triangles` (components and angles), numbers the Triangle events and matches every
  /// Removed event to the Triangle event it undoes; positions hold xyz per cloud point.
  void finish(const std::vector<std::array<float, 3>>& positions);
};

/// GrowthObserver that appends every event to a Recording.
class Recorder : public pcl_ipd::GrowthObserver {
public:
  /// Keeps at most `max_candidates` ranked candidates per edge (the best ones, and the chosen).
  explicit Recorder(Recording& out, std::size_t max_candidates = 16)
      : out_(out), max_candidates_(max_candidates) {}

  void seed(int component, const std::array<int, 3>& triangle) override;
  void triangle(const std::array<int, 3>& triangle, int from, int to) override;
  void edge(int from, int to, const std::vector<int>& ranked, int chosen) override;
  void boundary(int from, int to) override;
  void componentDone(int component) override;
  void removed(const std::array<int, 3>& triangle) override;

private:
  Recording& out_;
  std::size_t max_candidates_;
};

/// Events of a mesh read from a file: one Triangle event per triangle in file order (polygons
/// fan-triangulated), with components from shared vertices.
Recording recordingFromFaces(const std::vector<std::vector<int>>& faces, std::size_t point_count,
                             const std::vector<std::array<float, 3>>& positions);

/// Boundary loops of a triangle soup: edges used by exactly one triangle, chained into closed
/// loops (at vertices with several boundary edges any unused one is taken, so every boundary
/// edge ends up in exactly one loop). Also counts edges shared by more than two triangles.
struct BoundaryLoops {
  std::vector<std::vector<int>> loops;
  std::size_t boundary_edges = 0;
  std::size_t nonmanifold_edges = 0;
};
BoundaryLoops boundaryLoops(const std::vector<Tri>& triangles);

/// The state after the first `applied()` events of a recording.
class Replay {
public:
  Replay(const Recording& recording, std::size_t point_count);

  void reset();
  bool finished() const { return next_ >= rec_.events.size(); }
  std::size_t applied() const { return next_; }

  /// Applies events until `count` Triangle events have been applied, and the events that
  /// follow the last of them up to the next Triangle event (or the end).
  void applyTriangles(std::size_t count);
  /// Applies events up to and including the next Edge event (and the Boundary event that
  /// reports the same edge, if any): one step of the growth.
  void step();
  void applyAll();

  // --- the state ----------------------------------------------------------------------------
  std::size_t triangleEvents() const { return triangle_events_; } ///< applied Triangle events
  std::size_t triangles() const { return alive_; }                ///< triangles present
  std::size_t pointsUsed() const { return used_; }
  std::size_t frontSize() const { return front_.size(); }
  std::size_t boundarySize() const { return boundary_.size(); }
  int components() const { return components_; }
  bool alive(std::size_t triangle_event) const { return alive_flags_[triangle_event] != 0; }
  bool used(int point) const { return vertex_use_[point] > 0; }
  /// Index of the last applied Edge event, or -1 (also -1 once a later triangle moved on).
  long lastEdge() const { return last_edge_; }

  /// Undirected edges a < b packed as a * 2^32 + b.
  const std::unordered_set<std::uint64_t>& front() const { return front_; }
  const std::unordered_set<std::uint64_t>& boundary() const { return boundary_; }
  static std::uint64_t key(int a, int b);
  static int keyA(std::uint64_t k) { return static_cast<int>(k >> 32); }
  static int keyB(std::uint64_t k) { return static_cast<int>(k & 0xffffffffu); }

  /// Triangle events removed since the last takeRemovals(), for incremental rendering.
  std::vector<std::size_t> takeRemovals();
  /// Set whenever the front or boundary set changed; cleared by the caller.
  bool edges_changed = true;
  bool points_changed = true;

private:
  void apply(const Event& e);
  void addTriangle(const Tri& t, std::size_t number);
  void removeTriangle(const Tri& t, std::size_t number);
  void touchEdge(int a, int b, int delta);

  const Recording& rec_;
  std::size_t point_count_;
  std::size_t next_ = 0;
  std::size_t triangle_events_ = 0;
  std::size_t alive_ = 0;
  std::size_t used_ = 0;
  int components_ = 0;
  long last_edge_ = -1;
  std::vector<std::uint8_t> alive_flags_;
  std::vector<int> vertex_use_;
  std::unordered_map<std::uint64_t, int> edge_faces_; ///< triangles per undirected edge
  std::unordered_set<std::uint64_t> front_;
  std::unordered_set<std::uint64_t> boundary_;
  std::vector<std::size_t> removals_;
};

/// The triangles present once every event is applied, in event order.
std::vector<Tri> finalMesh(const Recording& recording, std::size_t point_count);

/// One line on an Edge event: its candidates and which one was taken, if any.
std::string describeEdge(const Event& edge);

/// Smallest corner angle of a triangle in degrees (0 for degenerate ones).
float minAngleDegrees(const std::array<float, 3>& a, const std::array<float, 3>& b,
                      const std::array<float, 3>& c);

} // namespace pcl_ipd_viewer
