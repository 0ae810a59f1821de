// pcl_ipd_check_mesh: the test checker (mesh_checker.h) on a mesh file, for the CLI tests and
// for meshes too large to check inside the program that made them (pcl_ipd_reconstruct
// -max_memory), and a writer of the test shapes' samples as binary PLY, for clouds of any size.
//
//   pcl_ipd_check_mesh mesh.{ply,off} [--no-intersections]
//     prints one line of key=value pairs; exit 0 when the mesh is a clean manifold, 1 if not,
//     2 when it cannot be read.
//   pcl_ipd_check_mesh --write shape n random|blue out.ply [seed]
#include "support/mesh_checker.h"
#include "support/mesh_io.h"
#include "support/shapes.h"

#include <cstdio>
#include <cstring>
#include <string>

namespace {

using namespace pcl_ipd_test;

int writeSample(int argc, char** argv) {
  if (argc < 6) return 2;
  const std::string shape = argv[2];
  const std::size_t n = std::stoull(argv[3]);
  const Sampling mode = std::strcmp(argv[4], "blue") == 0 ? Sampling::BlueNoise : Sampling::Random;
  const std::uint64_t seed = argc > 6 ? std::stoull(argv[6]) : 1;
  Sample s;
  if (shape == "sphere")
    s = sphere(n, seed, 1.0, Eigen::Vector3d::Zero(), mode);
  else if (shape == "torus")
    s = torus(n, seed, 1.0, 0.4, mode);
  else if (shape == "cube")
    s = cube(n, seed, 1.0, mode);
  else {
    std::fprintf(stderr, "unknown shape '%s' (sphere, torus, cube)\n", shape.c_str());
    return 2;
  }
  return writeBinaryPLY(argv[5], s.points) ? 0 : 2;
}

} // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--write") == 0) return writeSample(argc, argv);
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s mesh.{ply,off} [--no-intersections]\n"
                 "       %s --write sphere|torus|cube n random|blue out.ply [seed]\n",
                 argv[0], argv[0]);
    return 2;
  }
  bool intersections = true;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-intersections") == 0) intersections = false;
  }
  Points pts;
  Triangles tris;
  const std::string path = argv[1];
  const bool off = path.size() > 4 && path.compare(path.size() - 4, 4, ".off") == 0;
  if (!(off ? readOFF(path, pts, tris) : readPLY(path, pts, tris))) {
    std::fprintf(stderr, "cannot read '%s'\n", path.c_str());
    return 2;
  }
  const MeshReport r = checkMesh(pts, tris, intersections);
  std::printf("points=%zu triangles=%zu used=%zu components=%zu loops=%zu genus=%d clean=%d "
              "intersecting=%zu",
              pts.size(), r.triangles, r.vertices_used, r.components, r.boundary_loops, r.genus(),
              r.isCleanManifold() ? 1 : 0, r.self_intersecting_pairs);
  std::printf(" %s\n", r.summary().c_str());
  return r.isCleanManifold() ? 0 : 1;
}
