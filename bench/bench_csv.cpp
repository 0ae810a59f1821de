#include "bench_csv.h"

#include "bench_format.h"
#include "bench_quality.h"

#include <cstdint>
#include <functional>
#include <sstream>

namespace pcl_ipd_bench {
namespace {

// CSV cells never need quoting: the few free-text cells have their commas and quotes replaced.
std::string csvText(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '"' || c == '\n' || c == '\r') c = c == ',' ? ';' : ' ';
  return s;
}

std::string yesNo(bool b) {
  return b ? "yes" : "no";
}

struct Column {
  std::string name, doc;
  std::function<std::string(const Row&, const Summary&)> value;
};

using QualityField = std::function<std::string(const Quality&, const Row&)>;

// A column that is empty unless the row has quality numbers.
Column qualityColumn(const std::string& name, const std::string& doc, QualityField f) {
  return {name, doc, [f](const Row& r, const Summary& s) {
            return s.quality ? f(*s.quality, r) : std::string();
          }};
}

std::string integer(std::uint64_t v) {
  return std::to_string(v);
}

const std::vector<Column>& columns() {
  static const std::vector<Column> all = [] {
    std::vector<Column> c;
    c.push_back({"input", "row label: shape, requested size and noise, or the file name",
                 [](const Row& r, const Summary&) { return csvText(r.input.name); }});
    c.push_back({"family", "shape or file name; groups the rows (and the plot's lines)",
                 [](const Row& r, const Summary&) { return csvText(r.input.family); }});
    c.push_back(
        {"kind", "`sampled` (test/support/shapes.h) or `file`", [](const Row& r, const Summary&) {
           return std::string(r.input.sampled ? "sampled" : "file");
         }});
    c.push_back({"requested_points", "point count asked of the sampler (empty for files)",
                 [](const Row& r, const Summary&) {
                   return r.input.sampled ? std::to_string(r.input.requested) : std::string();
                 }});
    c.push_back({"points", "points given to every method (finite ones)",
                 [](const Row& r, const Summary&) { return std::to_string(r.input.points); }});
    c.push_back({"noise_sigma", "Gaussian noise along the normal, sigma in mean spacings (0: none)",
                 [](const Row& r, const Summary&) { return format("%g", r.input.noise); }});
    c.push_back({"mean_spacing", "mean nearest-neighbour distance of the points, input units",
                 [](const Row& r, const Summary&) { return format("%.6g", r.input.spacing); }});
    c.push_back({"truth", "what the dist_* columns measure to (empty: no ground truth)",
                 [](const Row& r, const Summary&) { return csvText(r.input.truth); }});
    c.push_back({"method", "`ipd`, `gp3`, `cgal`, `cgal-ss` or `ipd-kdtree`",
                 [](const Row& r, const Summary&) { return std::string(methodKey(r.method)); }});
    c.push_back({"status",
                 "`ok`, `failed: why`, `crashed (SIGNAL)`, `timeout (> N s)` or `skipped: why`",
                 [](const Row&, const Summary& s) { return csvText(s.status); }});
    c.push_back({"runs_ok", "repetitions that finished",
                 [](const Row&, const Summary& s) { return std::to_string(s.finished); }});
    c.push_back({"deterministic",
                 "`yes`: every finished repetition made the same triangle list; `order`: the "
                 "same triangles listed in another order; `no`: other triangles (empty: one run)",
                 [](const Row&, const Summary& s) { return s.deterministic; }});
    c.push_back({"total_s", "median wall time of the method, seconds (input conversion excluded)",
                 [](const Row&, const Summary& s) {
                   return s.finished ? format("%.4f", s.total) : std::string();
                 }});
    c.push_back({"total_min_s", "fastest repetition, seconds", [](const Row&, const Summary& s) {
                   return s.finished ? format("%.4f", s.total_min) : std::string();
                 }});
    c.push_back({"total_max_s", "slowest repetition, seconds", [](const Row&, const Summary& s) {
                   return s.finished ? format("%.4f", s.total_max) : std::string();
                 }});
    for (const char* stage : stageNames()) {
      const std::string name = stage;
      c.push_back({name + "_s",
                   "median seconds of the `" + name +
                       "` stage (empty: not a stage "
                       "of this method; see Methods)",
                   [name](const Row&, const Summary& s) {
                     const auto it = s.stages.find(name);
                     return it == s.stages.end() ? std::string() : format("%.4f", it->second);
                   }});
    }
    c.push_back({"peak_bytes",
                 "median peak resident memory of the run above its start, bytes (VmHWM after a "
                 "reset through /proc/self/clear_refs, minus VmRSS before)",
                 [](const Row&, const Summary& s) {
                   return s.finished ? format("%.0f", s.peak_bytes) : std::string();
                 }});
    c.push_back({"peak_bytes_per_point", "peak_bytes / points", [](const Row& r, const Summary& s) {
                   return s.finished && r.input.points
                              ? format("%.1f", s.peak_bytes / static_cast<double>(r.input.points))
                              : std::string();
                 }});
    c.push_back(qualityColumn("triangles", "output triangles",
                              [](const Quality& q, const Row&) { return integer(q.triangles); }));
    c.push_back(qualityColumn(
        "points_used_pct", "points that are a vertex of some triangle, %",
        [](const Quality& q, const Row& r) {
          return format("%.3f", r.input.points ? 100.0 * q.vertices_used / r.input.points : 0.0);
        }));
    c.push_back(qualityColumn("components", "edge-connected components",
                              [](const Quality& q, const Row&) { return integer(q.components); }));
    c.push_back(
        qualityColumn("boundary_loops", "holes: cycles of boundary edges",
                      [](const Quality& q, const Row&) { return integer(q.boundary_loops); }));
    c.push_back(
        qualityColumn("boundary_edges", "edges with one triangle",
                      [](const Quality& q, const Row&) { return integer(q.boundary_edges); }));
    c.push_back(
        qualityColumn("non_manifold_edges", "edges with more than two triangles",
                      [](const Quality& q, const Row&) { return integer(q.non_manifold_edges); }));
    c.push_back(qualityColumn(
        "non_manifold_vertices", "vertices whose triangles form more than one fan",
        [](const Quality& q, const Row&) { return integer(q.non_manifold_vertices); }));
    c.push_back(qualityColumn(
        "inconsistent_edges", "edges whose two triangles run the same way (orientation flips)",
        [](const Quality& q, const Row&) { return integer(q.inconsistent_edges); }));
    c.push_back(qualityColumn(
        "self_intersecting_pairs",
        "pairs of triangles that intersect other than in shared elements",
        [](const Quality& q, const Row&) { return integer(q.self_intersecting_pairs); }));
    c.push_back(qualityColumn(
        "degenerate_triangles", "repeated index or (near) zero area",
        [](const Quality& q, const Row&) { return integer(q.degenerate_triangles); }));
    c.push_back(
        qualityColumn("duplicate_triangles", "extra copies of a triangle",
                      [](const Quality& q, const Row&) { return integer(q.duplicate_triangles); }));
    c.push_back(qualityColumn(
        "euler", "Euler characteristic V - E + F of the whole mesh",
        [](const Quality& q, const Row&) { return std::to_string(q.euler_characteristic); }));
    c.push_back(
        qualityColumn("genus", "handles summed over components, (2 components - euler - loops) / 2",
                      [](const Quality& q, const Row&) { return format("%g", q.genus()); }));
    c.push_back({"truth_genus", "handles of the truth (sampled shape, or a file's own mesh)",
                 [](const Row& r, const Summary&) {
                   return r.input.truth_genus < 0 ? std::string()
                                                  : std::to_string(r.input.truth_genus);
                 }});
    c.push_back(qualityColumn(
        "min_angle_deg", "smallest triangle angle, degrees",
        [](const Quality& q, const Row&) { return format("%.3f", q.min_angle_deg); }));
    c.push_back(qualityColumn(
        "below_10deg_pct", "triangles with an angle below 10 degrees, %",
        [](const Quality& q, const Row&) { return format("%.3f", 100.0 * q.share_below_10deg); }));
    c.push_back(qualityColumn("outward_pct",
                              "triangles facing outward (right-hand rule) by the shape's analytic "
                              "normal, % (empty: the input has none)",
                              [](const Quality& q, const Row&) {
                                return q.has_outward ? format("%.3f", 100.0 * q.outward_fraction)
                                                     : std::string();
                              }));
    c.push_back(qualityColumn("back_faces_pct",
                              "triangles of a scan facing away from its sensor beyond a cosine of "
                              "-0.3, % (empty: the input is not a scan)",
                              [](const Quality& q, const Row&) {
                                return q.has_sensor ? format("%.3f", 100.0 * q.back_face_fraction)
                                                    : std::string();
                              }));
    c.push_back(qualityColumn("folded_pct",
                              "of a scan's triangles facing its sensor or away beyond a cosine of "
                              "0.3, those facing against most of their component's, % (empty: "
                              "the input is not a scan)",
                              [](const Quality& q, const Row&) {
                                return q.has_sensor ? format("%.3f", 100.0 * q.folded_fraction)
                                                    : std::string();
                              }));
    c.push_back(qualityColumn("dist_mean_spacings",
                              "area-weighted mean distance of the mesh to the truth, in mean "
                              "spacings (empty: no truth)",
                              [](const Quality& q, const Row&) {
                                return q.has_distance ? format("%.5f", q.distance_mean)
                                                      : std::string();
                              }));
    c.push_back(qualityColumn(
        "dist_max_spacings", "largest sampled distance of the mesh to the truth, in mean spacings",
        [](const Quality& q, const Row&) {
          return q.has_distance ? format("%.4f", q.distance_max) : std::string();
        }));
    c.push_back(
        qualityColumn("clean_manifold",
                      "`yes` when there are no non-manifold, inconsistent, intersecting, "
                      "degenerate or duplicate elements (holes allowed)",
                      [](const Quality& q, const Row&) { return yesNo(q.clean_manifold); }));
    c.push_back(qualityColumn(
        "check_s", "seconds the quality checks took (not in total_s)",
        [](const Quality& q, const Row&) { return format("%.3f", q.check_seconds); }));
    c.push_back({"quality_note", "why the quality columns are empty although the run finished",
                 [](const Row&, const Summary& s) { return csvText(s.quality_problem); }});
    return c;
  }();
  return all;
}

} // namespace

std::vector<std::pair<std::string, std::string>> csvColumns() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const Column& c : columns()) out.emplace_back(c.name, c.doc);
  return out;
}

std::string renderCsv(const std::vector<Row>& rows) {
  std::ostringstream csv;
  const auto& cols = columns();
  for (std::size_t i = 0; i < cols.size(); ++i) csv << (i ? "," : "") << cols[i].name;
  csv << "\n";
  for (const Row& r : rows) {
    const Summary s = summarize(r);
    for (std::size_t i = 0; i < cols.size(); ++i) csv << (i ? "," : "") << cols[i].value(r, s);
    csv << "\n";
  }
  return csv.str();
}

} // namespace pcl_ipd_bench
