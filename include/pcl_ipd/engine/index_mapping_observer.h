#pragma once
/// \file index_mapping_observer.h
/// \brief A GrowthObserver that renumbers points on the way through. No PCL.

#include <pcl_ipd/engine/types.h>

#include <array>
#include <cstddef>
#include <vector>

namespace pcl_ipd {

/// \brief Forwards every event to `target` with each point index v replaced by map[v]; -1
/// ("no point") stays -1. The engine uses it to report in input order, pcl::ImprovedIPD to
/// report in cloud indices. `Map` is any indexable container of integers (std::vector<int>,
/// pcl::Indices); it must outlive the observer.
template <class Map> class IndexMappingObserver : public GrowthObserver {
public:
  IndexMappingObserver(GrowthObserver& target, const Map& map) : target_(target), map_(map) {}
  void seed(int component, const std::array<int, 3>& t) override {
    target_.seed(component, map(t));
  }
  void triangle(const std::array<int, 3>& t, int from, int to) override {
    target_.triangle(map(t), map(from), map(to));
  }
  void edge(int from, int to, const std::vector<int>& ranked, int chosen) override {
    ranked_.resize(ranked.size());
    for (std::size_t c = 0; c < ranked.size(); ++c) ranked_[c] = map(ranked[c]);
    target_.edge(map(from), map(to), ranked_, map(chosen));
  }
  void removed(const std::array<int, 3>& t) override { target_.removed(map(t)); }
  void boundary(int from, int to) override { target_.boundary(map(from), map(to)); }
  void componentDone(int component) override { target_.componentDone(component); }

private:
  int map(int v) const { return v < 0 ? v : static_cast<int>(map_[v]); }
  std::array<int, 3> map(const std::array<int, 3>& t) const {
    return {map(t[0]), map(t[1]), map(t[2])};
  }
  GrowthObserver& target_;
  const Map& map_;
  std::vector<int> ranked_;
};

} // namespace pcl_ipd
