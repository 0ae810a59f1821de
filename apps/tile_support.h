#pragma once
/// \file tile_support.h
/// \brief What meshing a cloud in pieces needs, whether the pieces run one after another
/// (tiled_reconstruct.h) or as tasks on a cluster (slab_tasks.h): the points of one or more
/// binary files read a range of records at a time, the histogram the pieces are cut from, the
/// rim split that keeps the pieces' meshes apart (docs/algorithm.md §9), and the PLY writer
/// that streams the faces.

#include "cloud_reader.h"

#include <Eigen/Core>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ipd_cli {

using Tri = std::array<std::uint32_t, 3>; ///< indices of points in the source

/// \brief One or more binary PCD or PLY files read as one cloud: point ids run through the
/// files in the order given.
struct PointSource {
  std::vector<std::string> paths;
  std::vector<PointRecords> records;
  std::vector<std::uint64_t> first; ///< id of each file's first point
  std::uint64_t count = 0;
  bool doubles = false; ///< some coordinate is stored as a double
};

/// \brief Opens every file (see openPCDRecords(), openPLYRecords()). Returns "" or the error.
/// More than 2^31 - 1 points in all is an error: the PLY written has int indices.
std::string openPointSource(const std::vector<std::string>& paths, PointSource& source);

/// Records read at a time; also the unit of PointChunks.
constexpr std::uint64_t kPointChunk = 65536;

/// \brief Calls `each(id, p)` for every usable point (pcl_ipd::usablePosition) of the source in
/// id order. When `wanted` is given, only chunks c (ids [c kPointChunk, (c+1) kPointChunk)) with
/// wanted(c) are read, and the others skipped without reading. Returns "" or the error.
std::string scanPoints(const PointSource& source,
                       const std::function<void(std::uint64_t, const Eigen::Vector3d&)>& each,
                       const std::atomic<bool>* cancel = nullptr,
                       const std::function<bool(std::uint64_t)>& wanted = {});

/// \brief Where the usable points lie along the longest axis: a histogram of kHistogramBins,
/// and each chunk's range, so that a piece can skip the chunks it has no points in.
struct CloudProfile {
  static constexpr int kBins = 1 << 16;
  std::uint64_t usable = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int axis = 0;
  double start = 0, extent = 0; ///< along the axis
  std::vector<std::uint64_t> count;
  std::vector<std::pair<double, double>> chunk_range; ///< empty chunks: (inf, -inf)

  int bin(double x) const;
  double edge(int b) const { return start + extent * b / kBins; }
};

/// \brief Two passes over the source: the extent, then the profile.
std::string profileCloud(const PointSource& source, CloudProfile& profile,
                         const std::atomic<bool>* cancel = nullptr);

/// Median distance to the nearest other point, over `points`, copies left out (0 for fewer than
/// two distinct points).
double medianSpacing(const std::vector<Eigen::Vector3d>& points);

/// \brief The median spacing about each cut (at bin edges `cut_bins`), from about 20,000 points
/// of the bins nearest it (every n-th of them, where a bin is dense), read in one pass. A cut
/// with too few points gets the extent / sqrt(points) of the whole cloud.
std::string spacingsAtCuts(const PointSource& source, const CloudProfile& profile,
                           const std::vector<int>& cut_bins, std::vector<double>& spacings,
                           const std::atomic<bool>* cancel = nullptr);

/// \brief A piece's triangles near one of its cuts, in three.
struct RimSplit {
  static constexpr char kWritten = 0, kCarried = 1, kDropped = 2;
  std::vector<char> state;   ///< per triangle
  std::vector<int> finished; ///< carried vertices before rim_from, which get no new triangle
};

/// \brief The vertices of the triangles in `state` `rim` for which `outside(v)`: those of a rim
/// outside the region the next piece grows in, which are finished there. Ascending.
std::vector<int> rimFinished(const std::vector<std::array<int, 3>>& tris,
                             const std::vector<char>& state, char rim, std::size_t vertices,
                             const std::function<bool(int)>& outside);

/// \brief Splits a piece's triangles at a cut, for the piece beyond it to resume from. Points
/// lie at `along[v]`, the piece before the cut and what follows beyond it (for the other side,
/// negate along, cut and rim_from). Carried: every triangle with a vertex at or after `rim_from`
/// (the rim), but for the dropped ones: those beyond the cut, by their centroid, with every
/// vertex at or after rim_from, which the next piece grows anew. Every rim vertex gets one fan:
/// one before rim_from takes in its whole fan, one after it gets the dropped triangles at it
/// back. The carried vertices before rim_from are finished, so every triangle the next piece
/// makes lies at or after rim_from and every written one before it (docs/algorithm.md §9).
/// Looks at the triangles within `zone` before rim_from, and widens it until the fans fit.
/// \return false when no rim can be cut (the mesh is not a manifold there).
bool splitRim(const std::vector<std::array<int, 3>>& tris, const std::vector<double>& along,
              double cut, double rim_from, double zone, RimSplit& out);

/// \brief After `state[t] = RimSplit::kDropped` for some triangles of a piece's mesh (at the
/// vertices `touched`): until every vertex has one fan among the triangles not dropped, and one
/// among those of each rim (every state but kWritten and kDropped is a rim of its own), drops
/// the smaller fans at a vertex with more. The holes this leaves stay open: their vertices are
/// finished or not loaded by the piece that grows on.
void keepOneFan(const std::vector<std::array<int, 3>>& tris, std::size_t vertices,
                std::vector<char>& state, std::vector<int> touched);

/// \brief Streams faces to a scratch file beside the output; finish() writes the PLY (every
/// point of the source as a vertex, x, y, z, in id order, then the faces) and renames it into
/// place. Nothing is left behind unless finish() succeeds.
class FaceStream {
public:
  explicit FaceStream(std::string output);
  ~FaceStream();
  FaceStream(const FaceStream&) = delete;
  FaceStream& operator=(const FaceStream&) = delete;

  std::string open();
  /// \return false when the scratch file cannot be written (disk full).
  bool add(const Tri& t);
  std::uint64_t count() const { return count_; }
  const std::string& scratch() const { return faces_path_; }
  std::string finish(const PointSource& source, const std::string& comment);
  /// Removes what was written (as the destructor does, but now).
  void abort();

private:
  std::string output_, partial_, faces_path_;
  std::FILE* faces_ = nullptr;
  std::uint64_t count_ = 0;
  bool done_ = false;
};

} // namespace pcl_ipd_cli
