#pragma once
/// \file tiled_reconstruct.h
/// \brief Meshing a cloud file larger than the memory a run may use (pcl_ipd_reconstruct
/// -max_memory): slabs of the cloud are meshed in turn, each resumed from the rim of the one
/// before, and the mesh is streamed to the output file (docs/algorithm.md §9).

#include <pcl_ipd/engine/types.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ipd_cli {

struct TiledSettings {
  /// Bytes the run may use; the tile size follows from it (kTiledBytesPerPoint).
  std::uint64_t max_memory = 0;
  /// When not 0, the points of a tile's own slab, instead of what max_memory allows (tests).
  std::uint64_t tile_points = 0;
  pcl_ipd::Parameters params;
  pcl_ipd::ProgressCallback progress; ///< may be empty; false cancels
  /// Checked while the file is read; true cancels.
  const std::atomic<bool>* cancel = nullptr;
};

/// \brief One tile: its slab's points, and what it kept in memory and wrote.
struct TileStep {
  std::uint64_t loaded = 0;  ///< points in memory: its slab, the overlap, the rim carried in
  std::uint64_t given = 0;   ///< triangles carried in from the tile before
  std::uint64_t made = 0;    ///< triangles it added
  std::uint64_t written = 0; ///< triangles it wrote out (the rest go on, or were dropped)
  double spacing = 0;        ///< its median neighbour distance
  double cut = 0;            ///< where its slab ends along the axis (infinite for the last)
  double seconds = 0;
};

struct TiledReport {
  std::uint64_t points = 0;        ///< records in the file
  std::uint64_t usable = 0;        ///< finite ones
  std::uint64_t used = 0;          ///< vertices of the mesh written
  std::uint64_t triangles = 0;     ///< written
  int axis = 0;                    ///< the slabs are cut across x (0), y (1) or z (2)
  std::uint64_t budget_points = 0; ///< most points a tile may hold, from max_memory
  std::uint64_t max_loaded = 0;    ///< most points a tile held
  std::vector<TileStep> tiles;
  std::vector<std::string> warnings;
  bool cancelled = false; ///< the mesh written is the part made before the cancel
};

/// Peak bytes of a run per point it holds, measured on 1M-point clouds (docs/partitioned.md):
/// the engine's ~700, and the tile's own arrays.
constexpr std::uint64_t kTiledBytesPerPoint = 1000;

/// \brief Meshes the binary PCD or PLY file `input` (see openPCDRecords(), openPLYRecords()) in
/// tiles and writes the mesh to `output` as binary little-endian PLY: every point of the input as
/// a vertex (x, y, z), in file order, and the faces. The file appears only once complete (it is
/// written beside it and renamed). Returns "" or the error; nothing is written on error.
std::string reconstructTiled(const std::string& input, const std::string& output,
                             const TiledSettings& settings, TiledReport& report);

} // namespace pcl_ipd_cli
