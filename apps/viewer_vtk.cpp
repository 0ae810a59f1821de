#include "viewer_vtk.h"

#include <vtkCellData.h>
#include <vtkObjectFactory.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkTextProperty.h>

namespace pcl_ipd_viewer {
namespace vtk_parts {

vtkStandardNewMacro(KeyStyle);

void KeyStyle::OnKeyDown() {
  const std::string sym = ours();
  if (!sym.empty()) {
    key(sym, true);
    return;
  }
  Superclass::OnKeyDown();
}

void KeyStyle::OnChar() {
  if (ours().empty()) Superclass::OnChar();
}

std::string KeyStyle::ours() const {
  if (!key || !Interactor || Interactor->GetControlKey() || Interactor->GetAltKey()) return {};
  const char* s = Interactor->GetKeySym();
  const std::string sym = s ? s : "";
  return key(sym, false) ? sym : std::string();
}

const unsigned char kPaletteRGB[kPalette][3] = {{31, 119, 180},  {255, 127, 14},  {44, 160, 44},
                                                {214, 39, 40},   {148, 103, 189}, {140, 86, 75},
                                                {227, 119, 194}, {127, 127, 127}, {188, 189, 34},
                                                {23, 190, 207},  {174, 199, 232}, {255, 187, 120}};

void coolToWarm(vtkLookupTable* lut, bool reversed) {
  constexpr double anchors[3][3] = {{0.23, 0.30, 0.75}, {0.87, 0.87, 0.87}, {0.71, 0.02, 0.15}};
  constexpr int n = 256;
  lut->SetNumberOfTableValues(n);
  for (int i = 0; i < n; ++i) {
    double t = static_cast<double>(i) / (n - 1);
    if (reversed) t = 1.0 - t;
    const int seg = t < 0.5 ? 0 : 1;
    const double u = t < 0.5 ? 2 * t : 2 * t - 1;
    double rgb[3];
    for (int c = 0; c < 3; ++c)
      rgb[c] = anchors[seg][c] + u * (anchors[seg + 1][c] - anchors[seg][c]);
    lut->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
}

vtkSmartPointer<vtkTextActor> textActor(vtkRenderer* ren, int size) {
  auto t = make<vtkTextActor>();
  t->GetTextProperty()->SetFontSize(size);
  t->GetTextProperty()->SetColor(0.95, 0.95, 0.95);
  t->GetTextProperty()->SetFontFamilyToCourier();
  t->GetTextProperty()->ShadowOn();
  ren->AddActor2D(t);
  return t;
}

Chunk::Chunk(vtkPoints* points, vtkProperty* property, vtkRenderer* ren) {
  data->SetPoints(points);
  data->SetPolys(polys);
  order->SetName("order");
  component->SetName("component");
  quality->SetName("quality");
  for (vtkFloatArray* a : {order.Get(), component.Get(), quality.Get()})
    data->GetCellData()->AddArray(a);
  mapper->SetInputData(data);
  mapper->SetScalarModeToUseCellFieldData();
  mapper->ScalarVisibilityOn();
  mapper->UseLookupTableScalarRangeOn();
  mapper->SetResolveCoincidentTopologyToPolygonOffset(); // lines stay on top
  actor->SetMapper(mapper);
  actor->SetProperty(property);
  ren->AddActor(actor);
}

void Chunk::clear() {
  polys->Reset();
  for (vtkFloatArray* a : {order.Get(), component.Get(), quality.Get()}) a->Reset();
  dirty = true;
}

void Chunk::upload() {
  if (!dirty) return;
  polys->Modified();
  for (vtkFloatArray* a : {order.Get(), component.Get(), quality.Get()}) a->Modified();
  data->DeleteCells(); // drop cell links built for the old cells, if any
  data->Modified();
  dirty = false;
}

void Layer::init(vtkPoints* points, vtkRenderer* ren, const double rgb[3], double width) {
  data->SetPoints(points);
  mapper->SetInputData(data);
  mapper->ScalarVisibilityOff();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->SetPointSize(static_cast<float>(width));
  actor->GetProperty()->LightingOff();
  ren->AddActor(actor);
}

} // namespace vtk_parts
} // namespace pcl_ipd_viewer
