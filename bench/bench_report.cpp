#include "bench_report.h"

#include "bench_inputs.h"
#include "bench_quality.h"
#include "machine_info.h"

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace pcl_ipd_bench {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;

std::string format(const char* fmt, double v) {
  char text[64];
  std::snprintf(text, sizeof(text), fmt, v);
  return text;
}

/// Three significant digits or so, never scientific: timings span 1 ms to 10 min.
std::string seconds(double s) {
  return format(s >= 100 ? "%.0f" : s >= 10 ? "%.1f" : s >= 1 ? "%.2f" : "%.3f", s);
}

std::string grouped(unsigned long long n) {
  std::string digits = std::to_string(n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string percent(double fraction) {
  return format(fraction >= 0.9995 && fraction < 1 ? "%.2f" : "%.1f", 100.0 * fraction);
}

std::string mib(double bytes) {
  return format(bytes >= 100 * kMiB ? "%.0f" : "%.1f", bytes / kMiB);
}

// CSV cells never need quoting: the few free-text cells have their commas and quotes replaced.
std::string csvText(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '"' || c == '\n' || c == '\r') c = c == ',' ? ';' : ' ';
  return s;
}

// Markdown table cells: a '|' would end the cell.
std::string cell(std::string s) {
  std::string out;
  for (const char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string yesNo(bool b) {
  return b ? "yes" : "no";
}

// --- CSV -----------------------------------------------------------------------------------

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
    c.push_back({"method", "`ipd`, `gp3` or `cgal`",
                 [](const Row& r, const Summary&) { return std::string(methodKey(r.method)); }});
    c.push_back({"status",
                 "`ok`, `failed: why`, `crashed (SIGNAL)`, `timeout (> N s)` or `skipped: why`",
                 [](const Row&, const Summary& s) { return csvText(s.status); }});
    c.push_back({"runs_ok", "repetitions that finished",
                 [](const Row&, const Summary& s) { return std::to_string(s.finished); }});
    c.push_back({"deterministic",
                 "`yes` when every finished repetition made the same triangles in the same order",
                 [](const Row&, const Summary& s) {
                   return s.finished > 1 ? yesNo(s.deterministic) : std::string();
                 }});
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

// --- markdown ------------------------------------------------------------------------------

const char* stageLabel(const std::string& stage) {
  static const std::map<std::string, const char*> labels = {
      {"neighbours", "kNN"}, {"preparation", "prep"}, {"growth", "growth"},     {"holes", "holes"},
      {"output", "out"},     {"normals", "normals"},  {"delaunay", "Delaunay"}, {"mesh", "mesh"}};
  const auto it = labels.find(stage);
  return it == labels.end() ? stage.c_str() : it->second;
}

std::string stageText(const Summary& s) {
  std::string out;
  for (const char* stage : stageNames()) {
    const auto it = s.stages.find(stage);
    if (it == s.stages.end()) continue;
    out += (out.empty() ? "" : " · ") + std::string(stageLabel(stage)) + " " + seconds(it->second);
  }
  return out;
}

// A mesh's state in a few words: the defects that matter first.
std::string qualityGlance(const Summary& s) {
  if (!s.quality) return s.finished ? "–" : cell(s.status);
  const Quality& q = *s.quality;
  std::vector<std::string> parts;
  auto add = [&](std::uint64_t n, const char* what) {
    if (n) parts.push_back(grouped(n) + " " + what);
  };
  if (q.triangles == 0) return "no triangles";
  if (q.clean_manifold) parts.push_back(q.boundary_loops ? "manifold" : "closed manifold");
  add(q.boundary_loops, q.boundary_loops == 1 ? "hole" : "holes");
  add(q.non_manifold_edges, "n-m edges");
  add(q.non_manifold_vertices, "n-m vertices");
  add(q.inconsistent_edges, "flipped edges");
  add(q.self_intersecting_pairs, "intersecting pairs");
  add(q.degenerate_triangles + q.duplicate_triangles, "degenerate/duplicate");
  if (q.components > 1) parts.push_back(grouped(q.components) + " components");
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? ", " : "") + parts[i];
  if (q.has_distance) out += format("; d̄ %.3g", q.distance_mean);
  return out;
}

std::string timeCell(const Summary& s) {
  if (!s.finished) return cell(s.status);
  std::string t = seconds(s.total);
  if (!s.ok) t += " (" + cell(s.status) + ")";
  return t;
}

void writeHeader(std::ostringstream& md, const ReportContext& ctx) {
  const Options& o = *ctx.options;
  md << "# pcl_ipd benchmarks: ImprovedIPD beside GP3 and CGAL\n\n";
  if (!o.note.empty()) md << "> " << o.note << "\n\n";
  if (!ctx.complete) md << "> **Incomplete**: the run was still going when this was written.\n\n";
  md << "Generated by `pcl_ipd_bench` (started " << ctx.started << ", finished "
     << (ctx.complete ? ctx.finished : std::string("–")) << ") with\n\n```\n"
     << o.command << "\n```\n\n";
  md << "| machine | |\n|---|---|\n";
  for (const auto& [label, value] : machineInfo())
    md << "| " << label << " | " << cell(value) << " |\n";
  md << "| load average at start | " << ctx.load_started << " |\n";
  md << "| load average at the end | " << ctx.load_now << " |\n\n";
}

void writeMethods(std::ostringstream& md, const Options& o) {
  md << "## Methods\n\n";
  for (const Method m : o.methods)
    md << "- **" << methodName(m) << "** (`" << methodKey(m) << "`): " << methodDescription(m)
       << ".\n";
  md << "\nStages: ImprovedIPD reports kNN (the k-d tree and the queries), prep (cleaning, "
        "duplicates, spacing), growth, holes (closing small loops) and out (conversion to PCL "
        "polygons); GP3 normals (k-d tree, normal estimation, merging the fields) and mesh; CGAL "
        "Delaunay and mesh (the advancing front and collecting the faces).\n\n";
}

void writeMeasurement(std::ostringstream& md, const Options& o) {
  md << "## How it is measured\n\n"
     << "- Every run of a method is a forked child process: a crash or a hang (killed after "
     << format("%g", o.timeout)
     << " s) is reported as such and the benchmark goes on; after a timeout the method is not "
        "run on larger sizes of the same shape and noise. Runs stop repeating at the first that "
        "does not finish.\n"
     << "- Times are wall clock, medians over " << o.repeat
     << " repetition(s); the input's conversion to the method's own format (a "
        "`pcl::PointCloud<pcl::PointXYZ>`, or CGAL's points) happens before and is excluded.\n"
     << "- Peak memory: the child releases free heap (`malloc_trim`), resets its peak resident "
        "set (`/proc/self/clear_refs`), and reports the peak (`VmHWM`) after the run minus the "
        "resident set before it: what the method allocated and touched, including its output.\n"
     << "- Quality comes from the project's own checker (`test/support/mesh_checker.h`, the one "
        "the tests assert with), self-intersections included, computed in the child after the "
        "timing. \"Points used\" counts points that are a vertex of some triangle.\n"
     << "- Distance to the truth is one-sided, mesh to truth: each triangle is sampled at its "
        "centroid and its three edge midpoints (not at its vertices, which are input points); "
        "the mean weighs triangles by area, the max is over all samples; both are in mean "
        "spacings of the input. The truth is the analytic surface for sampled shapes (for "
        "genus2 the blended implicit function's |f| / |grad f|, a first-order distance), and "
        "the file's own mesh for the .off meshes and the bunny (point-to-triangle distance). It "
        "measures where the surface goes, not whether it covers the truth: a mesh with holes "
        "can score well.\n"
     << "- Inputs: shapes from `test/support/shapes.h` (blue-noise samples, seed " << kSampleSeed
     << "); noise moves each point along the surface normal by a Gaussian of the given sigma in "
        "mean spacings (seed "
     << kNoiseSeed
     << "). The distance still measures to the noise-free surface. Every method gets the same "
        "float positions; non-finite points of the files are left out.\n\n";
}

void writeOverview(std::ostringstream& md, const ReportContext& ctx, const std::vector<Row>& rows) {
  const Options& o = *ctx.options;
  md << "## Overview\n\n";
  if (!o.plot.empty())
    md << "![Total time against points, log-log, per shape and method](" << o.plot << ")\n\n";
  md << "Median total time in seconds and peak memory in MiB; then the mesh at a glance (d̄: "
        "mean distance to the truth in spacings).\n\n| input | points |";
  for (const Method m : o.methods) md << " " << methodName(m) << " [s] |";
  for (const Method m : o.methods) md << " " << methodName(m) << " [MiB] |";
  md << "\n|---|---:|";
  for (std::size_t i = 0; i < 2 * o.methods.size(); ++i) md << "---:|";
  md << "\n";
  // Rows of one input are adjacent (one per method), in the order of o.methods.
  for (std::size_t begin = 0; begin < rows.size();) {
    std::size_t end = begin;
    while (end < rows.size() && rows[end].input.name == rows[begin].input.name) ++end;
    std::map<Method, Summary> by;
    for (std::size_t k = begin; k < end; ++k) by[rows[k].method] = summarize(rows[k]);
    md << "| " << cell(rows[begin].input.name) << " | " << grouped(rows[begin].input.points)
       << " |";
    for (const Method m : o.methods) md << " " << (by.count(m) ? timeCell(by[m]) : "") << " |";
    for (const Method m : o.methods)
      md << " " << (by.count(m) && by[m].finished ? mib(by[m].peak_bytes) : "") << " |";
    md << "\n";
    begin = end;
  }
  md << "\n| input |";
  for (const Method m : o.methods) md << " " << methodName(m) << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < o.methods.size(); ++i) md << "---|";
  md << "\n";
  for (std::size_t begin = 0; begin < rows.size();) {
    std::size_t end = begin;
    while (end < rows.size() && rows[end].input.name == rows[begin].input.name) ++end;
    std::map<Method, std::string> glance;
    for (std::size_t k = begin; k < end; ++k) {
      const Row& r = rows[k];
      glance[r.method] = qualityGlance(summarize(r));
    }
    md << "| " << cell(rows[begin].input.name) << " |";
    for (const Method m : o.methods) md << " " << glance[m] << " |";
    md << "\n";
    begin = end;
  }
  md << "\n";
}

void writeDetails(std::ostringstream& md, const std::vector<Row>& rows) {
  md << "## Results per input\n\nTimes in seconds (medians), peak memory in MiB and bytes per "
        "point, distances in mean spacings (mean / max). Loops: boundary loops (holes); n-m: "
        "non-manifold edges / vertices; flips: inconsistently oriented edges; self-int.: "
        "intersecting triangle pairs; degen.: degenerate / duplicate triangles.\n\n";
  std::string family;
  for (const Row& r : rows) {
    if (r.input.family != family) {
      family = r.input.family;
      md << "### " << cell(family) << "\n\n"
         << "| input | points | method | status | total | stages | peak | B/pt | triangles | "
            "used % | comp. | loops | boundary edges | n-m | flips | self-int. | degen. | "
            "< 10° % | outward % | distance |\n"
         << "|---|---:|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            "---:|---:|---:|\n";
    }
    const Summary s = summarize(r);
    md << "| " << cell(r.input.name) << " | " << grouped(r.input.points) << " | "
       << methodName(r.method) << " | " << cell(s.status) << (s.deterministic ? "" : " ⚠") << " | ";
    if (s.finished)
      md << seconds(s.total) << " | " << stageText(s) << " | " << mib(s.peak_bytes) << " | "
         << format("%.0f", r.input.points ? s.peak_bytes / static_cast<double>(r.input.points) : 0)
         << " | ";
    else
      md << " | | | | ";
    if (const Quality* q = s.quality) {
      md << grouped(q->triangles) << " | "
         << percent(r.input.points ? static_cast<double>(q->vertices_used) / r.input.points : 0)
         << " | " << grouped(q->components) << " | " << grouped(q->boundary_loops) << " | "
         << grouped(q->boundary_edges) << " | " << grouped(q->non_manifold_edges) << " / "
         << grouped(q->non_manifold_vertices) << " | " << grouped(q->inconsistent_edges) << " | "
         << grouped(q->self_intersecting_pairs) << " | " << grouped(q->degenerate_triangles)
         << " / " << grouped(q->duplicate_triangles) << " | "
         << format("%.1f", 100.0 * q->share_below_10deg) << " | "
         << (q->has_outward ? percent(q->outward_fraction) : "–") << " | "
         << (q->has_distance
                 ? format("%.3g", q->distance_mean) + " / " + format("%.3g", q->distance_max)
                 : "–")
         << " |\n";
    } else {
      md << cell(s.quality_problem) << " | | | | | | | | | | | |\n";
    }
  }
  md << "\n";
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

std::string renderMarkdown(const ReportContext& ctx, const std::vector<Row>& rows) {
  std::ostringstream md;
  writeHeader(md, ctx);
  writeMethods(md, *ctx.options);
  writeMeasurement(md, *ctx.options);
  writeOverview(md, ctx, rows);
  writeDetails(md, rows);

  std::vector<std::string> warnings;
  for (const Row& r : rows)
    for (const std::string& w : repetitionWarnings(r)) warnings.push_back(w);
  for (const Row& r : rows) {
    const Summary s = summarize(r);
    if (s.finished && !s.peak_reset)
      warnings.push_back(r.input.name + ", " + methodName(r.method) +
                         ": the peak-memory counter could not be reset; the peak may include "
                         "the parent's");
  }
  if (!warnings.empty() || !ctx.notes.empty()) {
    md << "## Warnings and notes\n\n";
    for (const std::string& w : warnings) md << "- ⚠ " << w << "\n";
    for (const std::string& n : ctx.notes) md << "- " << n << "\n";
    md << "\n";
  }
  md << "## CSV columns\n\nOne row per input and method; empty cells mean not applicable.\n\n"
        "| column | meaning |\n|---|---|\n";
  for (const auto& [name, doc] : csvColumns()) md << "| `" << name << "` | " << doc << " |\n";
  return md.str();
}

std::string writeFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return "cannot write '" + tmp + "'";
    out << content;
    if (!out.flush()) return "cannot write '" + tmp + "'";
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return "cannot rename '" + tmp + "' to '" + path + "'";
  return {};
}

} // namespace pcl_ipd_bench
