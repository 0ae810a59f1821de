#pragma once
/// \file nearest_neighbours.h
/// \brief The engine's own exact k-nearest-neighbour search, used when no PCL search object is
/// given. No PCL.

#include <pcl_ipd/engine/types.h>

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace pcl_ipd {

/// \brief The k nearest other points of every point, exactly, as EngineInput expects them.
///
/// Writes points.size() * k entries to `neighbours`: for point p the entries [p*k, (p+1)*k) hold
/// the indices of its k nearest other points, nearest first, equal distances by index. The lists
/// do not depend on the thread count. (Where several points tie exactly at the k-th distance,
/// which of them makes the list is fixed by the tree, not by the index.) Lists of clouds with
/// fewer than k+1 points are padded with -1. Points must be finite.
///
/// Queries run in parallel (OpenMP) and report Progress with stage "neighbours"; returns false,
/// leaving `neighbours` incomplete, when the callback cancels.
bool nearestNeighbours(const std::vector<Eigen::Vector3d>& points, int k,
                       std::vector<int>& neighbours, const ProgressCallback& progress = {});

/// \brief The k nearest points among those with usable[p] != 0 (other than the query itself) of
/// each point in `queries`, exactly, nearest first.
///
/// Writes queries.size() * k entries to `neighbours`, those of queries[q] at [q*k, (q+1)*k),
/// padded with -1. Equal distances are ordered by index. Does not depend on the thread count.
void nearestNeighboursAmong(const std::vector<Eigen::Vector3d>& points,
                            const std::vector<char>& usable, const std::vector<int>& queries, int k,
                            std::vector<int>& neighbours);

/// Receives the list of queries[query]: `count` indices, nearest first. Called concurrently from
/// several threads, once per query, so it must only write what belongs to that query.
using NeighbourSink = std::function<void(int query, const int* list, int count)>;

/// \brief nearestNeighboursAmong() handing each list to `sink` as it is found, so that no array
/// of every list is held at once.
void nearestNeighboursAmong(const std::vector<Eigen::Vector3d>& points,
                            const std::vector<char>& usable, const std::vector<int>& queries, int k,
                            const NeighbourSink& sink);

} // namespace pcl_ipd
