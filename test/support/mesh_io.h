// Minimal mesh readers for the pcl_ipd tests: vertex positions and triangles only.
//
// Kept independent of PCL on purpose, so that ground-truth meshes do not pass through the I/O code
// of the library under test.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace pcl_ipd_test {

// Re-declared identically in every support header so that each header can be included alone.
using Points = std::vector<Eigen::Vector3d>;
using Triangles = std::vector<std::array<int, 3>>;

// Both readers clear pts and tris first, triangulate polygons as fans around their first vertex,
// skip faces with fewer than 3 vertices, and pass indices through unchecked (out-of-range indices
// are for checkMesh() to report). They return false, leaving pts and tris empty, on a missing or
// malformed file.

// OFF, COFF and NOFF: extra per-vertex and per-face values (colours, normals) are ignored; '#'
// starts a comment.
bool readOFF(const std::string& path, Points& pts, Triangles& tris);

// PLY, ascii or binary (little or big endian). The "vertex" element needs scalar x, y, z
// properties of any numeric type (other properties skipped, any order); the optional "face"
// element needs a list property "vertex_indices" or "vertex_index". Other elements are skipped.
bool readPLY(const std::string& path, Points& pts, Triangles& tris);

// Points as a binary little-endian PLY of float x, y, z (the layout scanners and the tiled CLI
// read in pieces); false when the file cannot be written.
bool writeBinaryPLY(const std::string& path, const Points& pts);

} // namespace pcl_ipd_test
