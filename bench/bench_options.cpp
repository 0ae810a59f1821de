#include "bench_options.h"

#include "bench_inputs.h"

#include <pcl_ipd/engine/types.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace pcl_ipd_bench {
namespace {

void printUsage(std::FILE* out) {
  const Options d;
  std::string shapes;
  for (const std::string& s : knownShapes()) shapes += (shapes.empty() ? "" : ",") + s;
  std::fprintf(
      out,
      "Usage: pcl_ipd_bench [options]\n"
      "\n"
      "Runs pcl::ImprovedIPD, PCL's greedy projection (with normal estimation) and, when built\n"
      "with CGAL, CGAL's advancing front on sampled shapes and data files, each run in a child\n"
      "process of its own, and reports time per stage, peak memory and mesh quality.\n"
      "\n"
      "Inputs:\n"
      "  --shapes LIST     sampled shapes, 'none' for no shapes (default: sphere,torus,genus2,\n"
      "                    cube,thinSlab; known: %s)\n"
      "  --sizes LIST      points per shape, k and M allowed (default: 10k,100k,1M)\n"
      "  --noise LIST      noise levels, Gaussian sigma along the normal in mean spacings, 0 for\n"
      "                    none (default: 0,0.1)\n"
      "  --sampling LIST   of blue,random,scan: blue-noise, independent uniform, or scan-line\n"
      "                    samples (lines 3x farther apart than their points) of each shape\n"
      "                    (default: blue,random)\n"
      "  --files LIST      .ply/.off/.pcd paths, or base names of the shipped data; 'none' for no\n"
      "                    files (default: bun_zipper.ply, the five .off meshes, the two LiDAR\n"
      "                    sweeps, milk.pcd, bun045.ply)\n"
      "Runs:\n"
      "  --methods LIST    of ipd,gp3,cgal,cgal-ss,ipd-kdtree,ipd-1block,ipd-sensor (default:\n"
      "                    all this build has but ipd-kdtree and ipd-1block; ipd-sensor runs\n"
      "                    on the files that are one scan each: the LiDAR sweeps, milk.pcd)\n"
      "  --repeat R        runs per input and method; times and memory are medians (default: %d)\n"
      "  --block-points N  ImprovedIPD's block size (setBlockPoints) for ipd and ipd-kdtree\n"
      "                    (default: the library's)\n"
      "  --timeout S       seconds a run may take before it is killed, and as long again for its\n"
      "                    quality checks (default: %g)\n"
      "  --quick           --sizes 10k,100k --repeat 1 unless those are given\n"
      "Output:\n"
      "  --markdown FILE   the report (default: standard output)\n"
      "  --csv FILE        one row per input and method, every metric\n"
      "  --plot FILE       an image the report links to, relative to it (made by gnuplot from\n"
      "                    the CSV: see bench/plot_times.gp)\n"
      "  --note TEXT       a line under the report's title\n"
      "  -h, --help        print this help and exit\n",
      shapes.c_str(), d.repeat, d.timeout);
}

[[noreturn]] void usageError(const std::string& message) {
  std::fprintf(stderr, "pcl_ipd_bench: %s (see --help)\n", message.c_str());
  std::exit(2);
}

std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    if (comma > start) items.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

double parseNumber(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    usageError(option + " expects a number, got '" + text + "'");
  return v;
}

std::size_t parseSize(const std::string& text) {
  std::string digits = text;
  double scale = 1;
  if (!digits.empty() && (digits.back() == 'k' || digits.back() == 'K')) scale = 1e3;
  if (!digits.empty() && (digits.back() == 'm' || digits.back() == 'M')) scale = 1e6;
  if (scale > 1) digits.pop_back();
  const double v = parseNumber("--sizes", digits) * scale;
  if (v != std::floor(v) || v < 100 || v > 1e8)
    usageError("--sizes: '" + text + "' is not a whole number of points in [100, 1e8]");
  return static_cast<std::size_t>(v);
}

// A base name of a shipped file stands for it, so that --files fandisk.off works from anywhere.
std::string resolveFile(const std::string& item) {
  if (item.find('/') != std::string::npos) return item;
  for (const std::string& path : shippedFiles()) {
    const std::string base = path.substr(path.find_last_of('/') + 1);
    if (item == base || item == base.substr(0, base.find_last_of('.'))) return path;
  }
  return item;
}

std::string shellQuoted(const std::string& arg) {
  if (!arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789-_./=,:+") == std::string::npos)
    return arg;
  std::string q = "'";
  for (const char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

} // namespace

Options parseOptions(int argc, char** argv) {
  Options o;
  for (const Method m : allMethods())
    if (methodByDefault(m)) o.methods.push_back(m);
  o.files = shippedFiles();
  bool quick = false, sizes_given = false, repeat_given = false;
  for (int i = 0; i < argc; ++i) o.command += (i ? " " : "") + shellQuoted(argv[i]);

  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      printUsage(stdout);
      std::exit(0);
    } else if (arg == "--shapes") {
      const std::string list = value();
      o.shapes = list == "none" ? std::vector<std::string>{} : splitList(list);
      const std::vector<std::string> known = knownShapes();
      for (const std::string& s : o.shapes)
        if (std::find(known.begin(), known.end(), s) == known.end())
          usageError("--shapes: unknown shape '" + s + "'");
    } else if (arg == "--sizes") {
      o.sizes.clear();
      for (const std::string& s : splitList(value())) o.sizes.push_back(parseSize(s));
      if (o.sizes.empty()) usageError("--sizes needs at least one size");
      sizes_given = true;
    } else if (arg == "--noise") {
      o.noise.clear();
      for (const std::string& s : splitList(value())) {
        const double sigma = parseNumber(arg, s);
        if (sigma < 0 || sigma > 2) usageError("--noise: sigma must be in [0, 2] spacings");
        o.noise.push_back(sigma);
      }
      if (o.noise.empty()) usageError("--noise needs at least one level");
    } else if (arg == "--sampling") {
      o.sampling.clear();
      for (const std::string& s : splitList(value())) {
        if (s == "blue")
          o.sampling.push_back(pcl_ipd_test::Sampling::BlueNoise);
        else if (s == "random")
          o.sampling.push_back(pcl_ipd_test::Sampling::Random);
        else if (s == "scan")
          o.sampling.push_back(pcl_ipd_test::Sampling::ScanLines);
        else
          usageError("--sampling: unknown sampling '" + s + "' (blue, random or scan)");
      }
      if (o.sampling.empty()) usageError("--sampling needs at least one of blue,random");
    } else if (arg == "--files") {
      const std::string list = value();
      o.files.clear();
      if (list != "none")
        for (const std::string& f : splitList(list)) o.files.push_back(resolveFile(f));
    } else if (arg == "--methods") {
      o.methods.clear();
      for (const std::string& key : splitList(value())) {
        const auto all = allMethods();
        const auto m =
            std::find_if(all.begin(), all.end(), [&](Method x) { return key == methodKey(x); });
        if (m == all.end()) usageError("--methods: unknown method '" + key + "'");
        if (!methodAvailable(*m))
          usageError("--methods: this build has no " + key + " (CGAL was not found at build time)");
        if (std::find(o.methods.begin(), o.methods.end(), *m) == o.methods.end())
          o.methods.push_back(*m);
      }
      if (o.methods.empty()) usageError("--methods needs at least one method");
    } else if (arg == "--block-points") {
      const double b = parseNumber(arg, value());
      if (b != std::floor(b) || (b != 0 && b < pcl_ipd::kMinBlockPoints) || b > 1e9)
        usageError("--block-points must be 0 or at least " +
                   std::to_string(pcl_ipd::kMinBlockPoints));
      o.block_points = static_cast<int>(b);
    } else if (arg == "--repeat") {
      const double r = parseNumber(arg, value());
      if (r != std::floor(r) || r < 1 || r > 100) usageError("--repeat must be in 1..100");
      o.repeat = static_cast<int>(r);
      repeat_given = true;
    } else if (arg == "--timeout") {
      o.timeout = parseNumber(arg, value());
      if (!(o.timeout > 0)) usageError("--timeout must be positive");
    } else if (arg == "--quick") {
      quick = true;
    } else if (arg == "--markdown") {
      o.markdown = value();
    } else if (arg == "--csv") {
      o.csv = value();
    } else if (arg == "--plot") {
      o.plot = value();
    } else if (arg == "--note") {
      o.note = value();
    } else {
      usageError("unknown argument '" + arg + "'");
    }
  }
  if (quick && !sizes_given) o.sizes = {10000, 100000};
  if (quick && !repeat_given) o.repeat = 1;
  return o;
}

} // namespace pcl_ipd_bench
