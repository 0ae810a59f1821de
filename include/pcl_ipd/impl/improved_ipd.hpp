#ifndef PCL_IPD_IMPL_IMPROVED_IPD_HPP_
#define PCL_IPD_IMPL_IMPROVED_IPD_HPP_

#include <pcl_ipd/engine/index_mapping_observer.h>
#include <pcl_ipd/engine/organized.h>
#include <pcl_ipd/engine/reconstruct.h>
#include <pcl_ipd/improved_ipd.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <utility>

template <typename PointInT> void pcl::ImprovedIPD<PointInT>::clearOutputs() {
  usable_.clear();
  const std::size_t n = input_ ? input_->size() : 0;
  point_states_.assign(n, pcl_ipd::PointState::None);
  part_ids_.assign(n, -1);
  boundary_loops_.clear();
  summary_ = pcl_ipd::Result();
}

template <typename PointInT>
void pcl::ImprovedIPD<PointInT>::reconstruct(pcl::PolygonMesh& output) {
  output.polygons.clear();
  // The base class reads input_->header before checking input_; a null cloud must not crash.
  if (!input_) {
    PCL_ERROR("[pcl::%s::reconstruct] No input cloud was given.\n", getClassName().c_str());
    output.cloud = pcl::PCLPointCloud2();
    clearOutputs();
    summary_.message = "no input cloud";
    return;
  }
  output.header = input_->header;
  pcl::toPCLPointCloud2(*input_, output.cloud);
  performReconstruction(output);
  // What PCL's base class leaves when initCompute() fails: an empty cloud, no polygons.
  if (init_failed_) {
    output.cloud.width = output.cloud.height = 0;
    output.cloud.data.clear();
  }
}

template <typename PointInT>
void pcl::ImprovedIPD<PointInT>::reconstruct(std::vector<pcl::Vertices>& polygons) {
  polygons.clear();
  if (!input_) {
    PCL_ERROR("[pcl::%s::reconstruct] No input cloud was given.\n", getClassName().c_str());
    clearOutputs();
    summary_.message = "no input cloud";
    return;
  }
  performReconstruction(polygons);
}

template <typename PointInT>
void pcl::ImprovedIPD<PointInT>::performReconstruction(pcl::PolygonMesh& output) {
  performReconstruction(output.polygons);
}

template <typename PointInT>
void pcl::ImprovedIPD<PointInT>::performReconstruction(std::vector<pcl::Vertices>& polygons) {
  polygons.clear();
  clearOutputs();
  if (!prepare()) return;
  // Growth resumed from given polygons has no grid form; everything else on an image can.
  const bool grid = params_.grid_mode != pcl_ipd::GridMode::Never && input_->isOrganized() &&
                    initial_polygons_.empty();
  if (!grid || !runOnGrid(polygons)) run(polygons);
  deinitCompute();
}

template <typename PointInT> bool pcl::ImprovedIPD<PointInT>::prepare() {
  const std::string class_name = getClassName();
  const char* name = class_name.c_str();
  init_failed_ = !initCompute();
  if (init_failed_) {
    PCL_ERROR("[pcl::%s::reconstruct] Invalid input cloud or indices.\n", name);
    summary_.message = "invalid input cloud or indices";
    return false;
  }
  std::string bad = pcl_ipd::validateParameters(params_);
  if (bad.empty() && point_viewpoints_)
    bad = pcl_ipd::validateViewpointCount(point_viewpoints_->size(), input_->size());
  if (!bad.empty()) {
    PCL_ERROR("[pcl::%s::reconstruct] %s.\n", name, bad.c_str());
    summary_.message = bad;
    deinitCompute();
    return false;
  }
  usable_.reserve(indices_->size());
  std::size_t invalid = 0, non_finite = 0;
  for (const auto idx : *indices_) {
    if (idx < 0 || static_cast<std::size_t>(idx) >= input_->size())
      ++invalid;
    else if (!pcl::isXYZFinite((*input_)[idx]))
      ++non_finite;
    else
      usable_.push_back(idx);
  }
  if (invalid > 0)
    PCL_WARN("[pcl::%s::reconstruct] %zu invalid indices were ignored.\n", name, invalid);
  // In an image, a pixel without a return is a hole, not a fault of the input.
  if (non_finite > 0 && !input_->isOrganized())
    PCL_WARN("[pcl::%s::reconstruct] %zu points with non-finite coordinates were ignored.\n", name,
             non_finite);
  if (usable_.size() < 3) {
    PCL_ERROR("[pcl::%s::reconstruct] Need at least 3 finite points, got %zu.\n", name,
              usable_.size());
    summary_.message = "fewer than three finite points";
    deinitCompute();
    return false;
  }
  return true;
}

template <typename PointInT>
void pcl::ImprovedIPD<PointInT>::run(std::vector<pcl::Vertices>& polygons) {
  const std::string class_name = getClassName();
  const char* name = class_name.c_str();
  const int n = static_cast<int>(usable_.size());

  // Float to double is exact: the mesh is decided on the very coordinates output.cloud holds.
  std::vector<Eigen::Vector3d> points(n);
  for (int p = 0; p < n; ++p)
    points[p] = (*input_)[usable_[p]].getVector3fMap().template cast<double>();
  std::vector<Eigen::Vector3d> normals;
  if constexpr (pcl::traits::has_normal_v<PointInT>) {
    if (params_.use_input_normals) {
      normals.resize(n);
      for (int p = 0; p < n; ++p)
        normals[p] = (*input_)[usable_[p]].getNormalVector3fMap().template cast<double>();
    }
  }

  // The user's search object, if any, on the distinct points the engine keeps; else the
  // engine's own exact k-d tree (without FLANN's per-query allocations).
  pcl_ipd::NeighbourSearch search;
  if (tree_) {
    search = [this](const std::vector<int>& kept, int stride, std::vector<int>& neighbours) {
      // Organised searches only approximate kNN; they are used as given, as PCL's own classes do.
      const int m = static_cast<int>(kept.size());
      pcl::IndicesPtr subset(new pcl::Indices(m));
      for (int i = 0; i < m; ++i) (*subset)[i] = usable_[kept[i]];
      tree_->setInputCloud(input_, subset);
      std::vector<int> local(input_->size(), -1);
      for (int i = 0; i < m; ++i) local[(*subset)[i]] = i;
      neighbours.assign(static_cast<std::size_t>(m) * stride, -1);
      constexpr int kChunk = 16384;
      for (int begin = 0; begin < m; begin += kChunk) {
        const int end = std::min(m, begin + kChunk);
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
        for (int i = begin; i < end; ++i) {
          pcl::Indices nn;
          std::vector<float> d2;
          tree_->nearestKSearch((*input_)[(*subset)[i]], stride + 1, nn, d2);
          int* dst = neighbours.data() + static_cast<std::size_t>(i) * stride;
          int e = 0;
          for (std::size_t j = 0; j < nn.size() && e < stride; ++j) {
            const int q =
                (nn[j] >= 0 && static_cast<std::size_t>(nn[j]) < local.size()) ? local[nn[j]] : -1;
            if (q != i) dst[e++] = q; // the engine ignores -1 entries
          }
        }
        if (progress_) {
          pcl_ipd::Progress pr;
          pr.stage = "neighbours";
          pr.done = static_cast<std::size_t>(end);
          pr.total = static_cast<std::size_t>(m);
          if (!progress_(pr)) return false;
        }
      }
      return true;
    };
  }
  pcl_ipd::EngineCallbacks callbacks;
  callbacks.progress = progress_;
  std::unique_ptr<pcl_ipd::IndexMappingObserver<pcl::Indices>> mapped;
  if (observer_) {
    mapped.reset(new pcl_ipd::IndexMappingObserver<pcl::Indices>(*observer_, usable_));
    callbacks.observer = mapped.get();
  }

  // The initial polygons in engine indices (positions in usable_).
  pcl_ipd::GivenMesh given;
  given.trusted = initial_trusted_;
  if (!initial_polygons_.empty()) {
    std::vector<int> local(input_->size(), -1);
    for (int p = 0; p < n; ++p) local[usable_[p]] = p;
    given.triangles.reserve(initial_polygons_.size());
    for (std::size_t t = 0; t < initial_polygons_.size(); ++t) {
      const auto& v = initial_polygons_[t].vertices;
      std::array<int, 3> tri{-1, -1, -1};
      for (std::size_t s = 0; s < 3 && v.size() == 3; ++s)
        tri[s] = v[s] >= 0 && static_cast<std::size_t>(v[s]) < local.size() ? local[v[s]] : -1;
      if (tri[0] < 0 || tri[1] < 0 || tri[2] < 0) {
        summary_.message = "initial polygon " + std::to_string(t) +
                           (v.size() != 3 ? " is not a triangle"
                                          : " uses a point outside the cloud, the indices, or "
                                            "with non-finite coordinates");
        PCL_ERROR("[pcl::%s::reconstruct] %s.\n", name, summary_.message.c_str());
        return;
      }
      given.triangles.push_back(tri);
    }
  }

  pcl_ipd::Parameters params = params_;
  if (use_sensor_origin_) {
    params.use_viewpoint = true;
    params.viewpoint = input_->sensor_origin_.template head<3>().template cast<double>();
  }
  std::vector<Eigen::Vector3d> viewpoints;
  if (point_viewpoints_) { // one per point of the cloud: prepare() checked
    viewpoints.resize(n);
    for (int p = 0; p < n; ++p) viewpoints[p] = (*point_viewpoints_)[usable_[p]];
  } else if constexpr (pcl::traits::has_field<PointInT, pcl::fields::vp_x>::value) {
    if (use_viewpoint_fields_) {
      viewpoints.resize(n);
      for (int p = 0; p < n; ++p) {
        const PointInT& q = (*input_)[usable_[p]];
        viewpoints[p] = Eigen::Vector3f(q.vp_x, q.vp_y, q.vp_z).template cast<double>();
      }
    }
  }
  pcl_ipd::Result result =
      pcl_ipd::resumeFromMesh(points, normals, given, params, callbacks, search, viewpoints);
  viewpoints = std::vector<Eigen::Vector3d>();
  given = pcl_ipd::GivenMesh();
  points = std::vector<Eigen::Vector3d>();
  normals = std::vector<Eigen::Vector3d>();
  publish(std::move(result), &usable_, polygons);
}

template <typename PointInT>
bool pcl::ImprovedIPD<PointInT>::runOnGrid(std::vector<pcl::Vertices>& polygons) {
  const std::string class_name = getClassName();
  const char* name = class_name.c_str();
  // Pixels are the engine's int indices; an image with more is grown like any large cloud.
  if (input_->size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) return false;
  pcl_ipd::GridInput grid;
  grid.width = static_cast<int>(input_->width);
  grid.height = static_cast<int>(input_->height);
  // Pixels outside the indices or without a finite point are holes of the image.
  grid.points.assign(input_->size(),
                     Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (const auto idx : usable_)
    grid.points[idx] = (*input_)[idx].getVector3fMap().template cast<double>();
  grid.sensor_origin = input_->sensor_origin_.template head<3>().template cast<double>();
  grid.sensor_orientation = input_->sensor_orientation_.template cast<double>();
  pcl_ipd::EngineCallbacks callbacks;
  callbacks.progress = progress_;
  callbacks.observer = observer_.get(); // pixels are cloud indices
  pcl_ipd::Result result = pcl_ipd::triangulateGrid(grid, params_, callbacks);
  grid = pcl_ipd::GridInput();
  // Not an image seen from its sensor pose: grown instead, unless the grid was asked for.
  if (result.projection.empty() && !result.cancelled &&
      params_.grid_mode == pcl_ipd::GridMode::Auto) {
    PCL_WARN("[pcl::%s::reconstruct] The organized cloud is meshed by region growing, not on its "
             "pixel grid: %s.\n",
             name, result.message.c_str());
    return false;
  }
  publish(std::move(result), nullptr, polygons);
  return true;
}

template <typename PointInT>
void pcl::ImprovedIPD<PointInT>::publish(pcl_ipd::Result result, const pcl::Indices* to_cloud,
                                         std::vector<pcl::Vertices>& polygons) {
  const std::string class_name = getClassName();
  const char* name = class_name.c_str();
  const auto out_start = std::chrono::steady_clock::now();
  const auto cloud = [to_cloud](int v) {
    return static_cast<pcl::index_t>(to_cloud ? (*to_cloud)[v] : v);
  };
  const int n = static_cast<int>(result.states.size());

  for (const auto& w : result.warnings) PCL_WARN("[pcl::%s::reconstruct] %s.\n", name, w.c_str());
  if (result.cancelled)
    PCL_WARN("[pcl::%s::reconstruct] %s.\n", name, result.message.c_str());
  else if (!result.ok)
    PCL_ERROR("[pcl::%s::reconstruct] %s.\n", name, result.message.c_str());

  polygons.resize(result.triangles.size());
  for (std::size_t t = 0; t < result.triangles.size(); ++t) {
    auto& v = polygons[t].vertices;
    v.resize(3);
    for (int s = 0; s < 3; ++s) v[s] = cloud(result.triangles[t][s]);
  }
  for (int p = 0; p < n; ++p) {
    point_states_[cloud(p)] = result.states[p];
    part_ids_[cloud(p)] = result.part_ids[p];
  }
  boundary_loops_.reserve(result.boundary_loops.size());
  for (const auto& loop : result.boundary_loops) {
    pcl::Indices l(loop.size());
    for (std::size_t a = 0; a < loop.size(); ++a) l[a] = cloud(loop[a]);
    boundary_loops_.push_back(std::move(l));
  }
  // Keep the summary small: the triangles and per-point arrays now live in the PCL outputs.
  result.triangles.clear();
  result.triangles.shrink_to_fit();
  result.states.clear();
  result.part_ids.clear();
  result.boundary_loops.clear();
  summary_ = std::move(result);
  summary_.times.output +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - out_start).count();
}

#define PCL_INSTANTIATE_ImprovedIPD(T) template class PCL_EXPORTS pcl::ImprovedIPD<T>;

#endif // PCL_IPD_IMPL_IMPROVED_IPD_HPP_
