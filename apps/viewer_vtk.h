#pragma once
/// \file viewer_vtk.h
/// \brief VTK building blocks of pcl_ipd_viewer's scene: the key-filtering interactor style,
/// the mesh chunks, line/point layers, colour maps and text. Included by viewer_scene.cpp only.

#include <pcl/visualization/interactor_style.h>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include <cstddef>
#include <functional>
#include <string>

namespace pcl_ipd_viewer {
namespace vtk_parts {

template <typename T> vtkSmartPointer<T> make() {
  return vtkSmartPointer<T>::New();
}

/// PCL's interactor style with the viewer's keys taken out before PCL sees them: `key(keysym,
/// act)` says whether the viewer handles a key and, with act, handles it.
class KeyStyle : public pcl::visualization::PCLVisualizerInteractorStyle {
public:
  static KeyStyle* New();

  std::function<bool(const std::string&, bool)> key;

  void OnKeyDown() override;
  void OnChar() override;

private:
  /// The key's symbol when the viewer handles it (never with Ctrl or Alt: PCL's camera keys).
  std::string ours() const;

public:
  // No semicolon (-Wpedantic: extra ';'), and last, where clang-format leaves it alone.
  vtkTypeMacro(KeyStyle, pcl::visualization::PCLVisualizerInteractorStyle)
};

/// Categorical colours for components (Tableau 10 and two more).
constexpr int kPalette = 12;
extern const unsigned char kPaletteRGB[kPalette][3];

/// Moreland's cool-to-warm map (blue, grey, red), sampled into a 256-entry table.
void coolToWarm(vtkLookupTable* lut, bool reversed);

vtkSmartPointer<vtkTextActor> textActor(vtkRenderer* ren, int size);

/// A slice of the mesh: kChunk consecutive triangle numbers. A frame re-uploads only the slices
/// it changed (the last one while growing), not the whole mesh.
constexpr std::size_t kChunk = 1 << 16;

struct Chunk {
  vtkSmartPointer<vtkPolyData> data = make<vtkPolyData>();
  vtkSmartPointer<vtkCellArray> polys = make<vtkCellArray>();
  vtkSmartPointer<vtkFloatArray> order = make<vtkFloatArray>();
  vtkSmartPointer<vtkFloatArray> component = make<vtkFloatArray>();
  vtkSmartPointer<vtkFloatArray> quality = make<vtkFloatArray>();
  vtkSmartPointer<vtkPolyDataMapper> mapper = make<vtkPolyDataMapper>();
  vtkSmartPointer<vtkActor> actor = make<vtkActor>();
  bool dirty = false;

  /// Shares the scene's points and the mesh property; adds its actor to `ren`.
  Chunk(vtkPoints* points, vtkProperty* property, vtkRenderer* ren);
  void clear();
  /// Marks what changed as modified (so VTK uploads it with the next frame).
  void upload();
};

/// Lines or points over the scene's points, in one colour.
struct Layer {
  vtkSmartPointer<vtkPolyData> data = make<vtkPolyData>();
  vtkSmartPointer<vtkPolyDataMapper> mapper = make<vtkPolyDataMapper>();
  vtkSmartPointer<vtkActor> actor = make<vtkActor>();

  void init(vtkPoints* points, vtkRenderer* ren, const double rgb[3], double width);
  void show(bool on) { actor->SetVisibility(on ? 1 : 0); }
};

} // namespace vtk_parts
} // namespace pcl_ipd_viewer
