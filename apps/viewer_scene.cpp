#include "viewer_scene.h"

#include "viewer_vtk.h"

#include <pcl/visualization/pcl_visualizer.h>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkScalarBarActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>

namespace pcl_ipd_viewer {

const char* colouringName(Colouring c) {
  switch (c) {
  case Colouring::Component:
    return "component";
  case Colouring::Quality:
    return "quality";
  default:
    return "order";
  }
}

using namespace vtk_parts;

struct Scene::Impl {
  Impl(const std::vector<std::array<float, 3>>& p, const Recording& r, const SceneOptions& o)
      : pos(p), rec(r), opt(o) {}
  ~Impl() {
    // The window, its interactor and the interactor's style hold references to each other once
    // PCLVisualizer has linked them: left linked, the cycle (and the whole pipeline it reaches)
    // is never freed.
    if (vtkRenderWindowInteractor* iren = win->GetInteractor()) {
      iren->SetInteractorStyle(nullptr);
      iren->SetRenderWindow(nullptr);
    }
    win->SetInteractor(nullptr);
  }

  const std::vector<std::array<float, 3>>& pos;
  const Recording& rec;
  SceneOptions opt;
  Colouring colouring = Colouring::Order;
  bool help_visible = false;

  vtkSmartPointer<vtkRenderWindow> win = make<vtkRenderWindow>();
  vtkSmartPointer<vtkRenderer> ren = make<vtkRenderer>();
  /// Layer on top, same camera: the step's edge and candidates stay visible behind the mesh.
  vtkSmartPointer<vtkRenderer> overlay = make<vtkRenderer>();
  vtkSmartPointer<KeyStyle> style = make<KeyStyle>();
  std::unique_ptr<pcl::visualization::PCLVisualizer> viewer;
  vtkSmartPointer<vtkPoints> points = make<vtkPoints>();

  // The mesh: one cell per Triangle event, so triangle number n is cell n % kChunk of chunk
  // n / kChunk; removed triangles become degenerate cells.
  std::vector<std::unique_ptr<Chunk>> chunks;
  vtkSmartPointer<vtkProperty> mesh_property = make<vtkProperty>();
  std::size_t synced = 0;

  Layer cloud, front, boundary, seeds, loops, edge, candidates;
  vtkSmartPointer<vtkUnsignedCharArray> candidate_rgb = make<vtkUnsignedCharArray>();
  std::vector<std::pair<std::size_t, Tri>> seed_events; ///< (event index, triangle)
  std::size_t seeds_drawn = static_cast<std::size_t>(-1);
  bool loops_valid = false;
  PointsMode points_drawn = PointsMode::Off;
  bool points_dirty = true;

  vtkSmartPointer<vtkLookupTable> lut_order = make<vtkLookupTable>();
  vtkSmartPointer<vtkLookupTable> lut_component = make<vtkLookupTable>();
  vtkSmartPointer<vtkLookupTable> lut_quality = make<vtkLookupTable>();
  vtkSmartPointer<vtkScalarBarActor> bar = make<vtkScalarBarActor>();
  vtkSmartPointer<vtkTextActor> status, step, help, note;

  std::function<bool()> tick;
  int timer_id = -1;

  void build();
  void setupCamera();
  void applyColouring();
  Chunk& chunk(std::size_t index);
  const char* current_array = "order";
  vtkLookupTable* current_lut = nullptr;
  void rebuildPoints(const Replay& r);
  void syncStep(const Replay& r, bool show);
  static void onTimer(vtkObject*, unsigned long, void* client, void* call);
};

void Scene::Impl::build() {
  if (opt.offscreen) win->SetOffScreenRendering(1);
  int argc = 1;
  char arg0[] = "pcl_ipd_viewer";
  char* argv[] = {arg0, nullptr};
  viewer.reset(new pcl::visualization::PCLVisualizer(argc, argv, ren, win, opt.title, style,
                                                     !opt.offscreen));
  viewer->setShowFPS(false);
  win->SetNumberOfLayers(2);
  overlay->SetLayer(1);
  overlay->InteractiveOff();
  overlay->SetActiveCamera(ren->GetActiveCamera());
  win->AddRenderer(overlay);
  viewer->setSize(opt.width, opt.height);
  ren->SetBackground(0.06, 0.07, 0.09);
  ren->SetBackground2(0.24, 0.26, 0.31);
  ren->GradientBackgroundOn();

  // Non-finite points are never referenced; park them on a finite one to keep bounds sane.
  std::array<float, 3> park{{0.f, 0.f, 0.f}};
  for (const auto& p : pos)
    if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
      park = p;
      break;
    }
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(pos.size()));
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const auto& p = pos[i];
    const bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    points->SetPoint(static_cast<vtkIdType>(i), finite ? p.data() : park.data());
  }

  // --- mesh (its chunks are made as the triangles come)
  vtkProperty* mp = mesh_property;
  mp->SetInterpolationToFlat();
  mp->SetAmbient(0.2);
  mp->SetDiffuse(0.8);
  mp->SetSpecular(0.1);
  mp->SetEdgeColor(0.1, 0.1, 0.1);
  mp->SetEdgeVisibility(opt.edges ? 1 : 0);

  const std::size_t triangles = std::max<std::size_t>(rec.triangles.size(), 2);
  // Cool to warm (blue, grey, red) keeps clear of the overlays' yellow, magenta and cyan.
  coolToWarm(lut_order, false);
  lut_order->SetTableRange(0.0, static_cast<double>(triangles - 1));
  coolToWarm(lut_quality, true); // red: sliver, blue: equilateral
  lut_quality->SetTableRange(0.0, 60.0);
  lut_component->IndexedLookupOn();
  lut_component->SetNumberOfTableValues(kPalette);
  const int shown = std::max(1, std::min(kPalette, rec.components));
  for (int c = 0; c < kPalette; ++c) {
    const auto* rgb = kPaletteRGB[c];
    lut_component->SetTableValue(c, rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0, 1.0);
    if (c < shown) lut_component->SetAnnotation(static_cast<double>(c), std::to_string(c));
  }

  // --- overlays
  const double grey[3] = {0.75, 0.75, 0.78}, yellow[3] = {1.0, 0.9, 0.0},
               magenta[3] = {1.0, 0.1, 0.9}, white[3] = {1.0, 1.0, 1.0}, cyan[3] = {0.0, 1.0, 1.0};
  const double scale = std::max(0.6, std::min(opt.width / 1024.0, opt.height / 768.0));
  cloud.init(points, ren, grey, 2.0 * scale);
  front.init(points, ren, yellow, 2.5 * scale);
  boundary.init(points, ren, magenta, 2.5 * scale);
  seeds.init(points, ren, white, 3.0 * scale);
  loops.init(points, ren, magenta, 3.5 * scale);
  edge.init(points, overlay, cyan, 5.0 * scale);
  candidates.init(points, overlay, white, 12.0 * scale);
  for (Layer* l : {&front, &boundary, &loops, &edge, &seeds})
    l->actor->GetProperty()->RenderLinesAsTubesOn();
  candidates.actor->GetProperty()->RenderPointsAsSpheresOn();
  candidates.actor->GetProperty()->LightingOn();
  candidate_rgb->SetNumberOfComponents(3);
  candidates.data->GetCellData()->SetScalars(candidate_rgb);
  candidates.mapper->ScalarVisibilityOn();
  candidates.mapper->SetScalarModeToUseCellData();
  loops.show(false);
  edge.show(false);
  candidates.show(false);
  for (std::size_t i = 0; i < rec.events.size(); ++i)
    if (rec.events[i].type == EventType::Seed) seed_events.emplace_back(i, rec.events[i].tri);

  const int font = std::max(8, static_cast<int>(std::lround(14 * scale)));
  status = textActor(ren, font);
  status->SetPosition(8, 8);
  step = textActor(ren, font);
  step->SetPosition(8, 8 + 2 * (font + 4) + 4);
  help = textActor(ren, font);
  help->SetInput(opt.help.c_str());
  help->GetTextProperty()->SetVerticalJustificationToTop();
  help->GetTextProperty()->SetBackgroundColor(0.0, 0.0, 0.0);
  help->GetTextProperty()->SetBackgroundOpacity(0.75);
  help->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  help->SetPosition(0.01, 0.98);
  help->SetVisibility(0);
  note = textActor(ren, std::max(9, font - 2));
  note->GetTextProperty()->SetJustificationToRight();
  note->GetTextProperty()->SetVerticalJustificationToTop();
  note->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  note->SetPosition(0.99, 0.99);
  note->SetInput(opt.legend_note.c_str());

  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.0f");
  bar->SetMaximumWidthInPixels(static_cast<int>(110 * scale));
  bar->SetPosition(0.88, 0.12);
  bar->SetWidth(0.11);
  bar->SetHeight(0.7);
  bar->GetLabelTextProperty()->SetFontSize(font);
  bar->GetTitleTextProperty()->SetFontSize(font);
  bar->SetUnconstrainedFontSize(true);
  bar->SetVerticalTitleSeparation(font / 2);
  bar->SetTextPad(4);
  ren->AddActor2D(bar);

  colouring = opt.colouring;
  applyColouring();
  setupCamera();
}

void Scene::Impl::setupCamera() {
  double b[6] = {0, 0, 0, 0, 0, 0};
  points->GetBounds(b);
  const double centre[3] = {(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
  double d[3] = {opt.view[0], opt.view[1], opt.view[2]};
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(len > 0))
    d[0] = d[1] = 0, d[2] = 1;
  else
    for (double& x : d) x /= len;
  vtkCamera* cam = ren->GetActiveCamera();
  cam->SetFocalPoint(centre);
  cam->SetPosition(centre[0] + d[0], centre[1] + d[1], centre[2] + d[2]);
  if (std::abs(d[1]) < 0.95)
    cam->SetViewUp(0, 1, 0);
  else
    cam->SetViewUp(0, 0, 1);
  cam->SetViewAngle(30);
  ren->ResetCamera(b);
  cam->Zoom(1.15);
  ren->ResetCameraClippingRange(b);
}

void Scene::Impl::applyColouring() {
  vtkLookupTable* lut = lut_order;
  const char* array = "order";
  std::string title = opt.from_file ? "face order" : "growth order";
  if (colouring == Colouring::Component) {
    lut = lut_component;
    array = "component";
    title = rec.components > kPalette ? "component (mod 12)" : "component";
  } else if (colouring == Colouring::Quality) {
    lut = lut_quality;
    array = "quality";
    title = "min angle (deg)";
  }
  for (auto& c : chunks) {
    c->mapper->SelectColorArray(array);
    c->mapper->SetLookupTable(lut);
  }
  current_array = array;
  current_lut = lut;
  bar->SetLookupTable(lut);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(colouring == Colouring::Quality ? 7 : 5);
  // Categories get a short bar, one swatch each.
  const int swatches = std::max(1, std::min(kPalette, rec.components));
  bar->SetHeight(colouring == Colouring::Component ? std::min(0.7, 0.08 * swatches) : 0.7);
}

Chunk& Scene::Impl::chunk(std::size_t index) {
  while (chunks.size() <= index) {
    chunks.emplace_back(new Chunk(points, mesh_property, ren));
    chunks.back()->mapper->SelectColorArray(current_array);
    chunks.back()->mapper->SetLookupTable(current_lut);
  }
  return *chunks[index];
}

void Scene::Impl::rebuildPoints(const Replay& r) {
  const PointsMode mode = opt.points;
  cloud.show(mode != PointsMode::Off);
  if (mode == PointsMode::Off) return;
  if (!points_dirty && mode == points_drawn && mode == PointsMode::All) return;
  auto verts = make<vtkCellArray>();
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const auto& p = pos[i];
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
    if (mode == PointsMode::Unused && r.used(static_cast<int>(i))) continue;
    const vtkIdType id = static_cast<vtkIdType>(i);
    verts->InsertNextCell(1, &id);
  }
  cloud.data->SetVerts(verts);
  points_drawn = mode;
  points_dirty = false;
}

static void setLines(Layer& layer, const std::unordered_set<std::uint64_t>& edges) {
  auto cells = make<vtkCellArray>();
  cells->AllocateEstimate(static_cast<vtkIdType>(edges.size()), 2);
  for (const std::uint64_t k : edges) {
    const vtkIdType ids[2] = {Replay::keyA(k), Replay::keyB(k)};
    cells->InsertNextCell(2, ids);
  }
  layer.data->SetLines(cells);
}

void Scene::Impl::syncStep(const Replay& r, bool show) {
  const long index = r.lastEdge();
  const bool on = show && index >= 0;
  edge.show(on);
  candidates.show(on);
  if (!on) return;
  const Event& e = rec.events[static_cast<std::size_t>(index)];
  auto line = make<vtkCellArray>();
  const vtkIdType ids[2] = {e.from, e.to};
  line->InsertNextCell(2, ids);
  edge.data->SetLines(line);
  auto verts = make<vtkCellArray>();
  candidate_rgb->Reset();
  for (std::uint32_t c = 0; c < e.stored; ++c) {
    const vtkIdType id = rec.candidates[e.first + c];
    verts->InsertNextCell(1, &id);
    // Green: taken; red: tried and rejected (ranked better than the one taken); grey: not tried.
    const int rank = static_cast<int>(c);
    const bool chosen = id == e.value;
    const bool rejected = e.chosen_rank < 0 || (!chosen && rank < e.chosen_rank);
    const unsigned char rgb[3] = {static_cast<unsigned char>(chosen     ? 40
                                                             : rejected ? 235
                                                                        : 150),
                                  static_cast<unsigned char>(chosen     ? 230
                                                             : rejected ? 50
                                                                        : 150),
                                  static_cast<unsigned char>(chosen     ? 60
                                                             : rejected ? 50
                                                                        : 150)};
    candidate_rgb->InsertNextTypedTuple(rgb);
  }
  candidates.data->SetVerts(verts);
  candidate_rgb->Modified();
}

void Scene::Impl::onTimer(vtkObject*, unsigned long, void* client, void* call) {
  auto* self = static_cast<Impl*>(client);
  if (!call || *static_cast<int*>(call) != self->timer_id) return;
  // Idle (paused, nothing pressed): no frame, so a paused viewer costs no CPU.
  if (self->tick && self->tick()) self->win->Render();
}

// --- Scene --------------------------------------------------------------------------------------

Scene::Scene(const std::vector<std::array<float, 3>>& positions, const Recording& recording,
             const SceneOptions& options)
    : impl_(new Impl(positions, recording, options)) {
  impl_->build();
}

Scene::~Scene() = default;

void Scene::restart() {
  Impl& s = *impl_;
  for (auto& c : s.chunks) {
    c->clear();
    c->upload();
  }
  s.synced = 0;
  s.seeds_drawn = static_cast<std::size_t>(-1);
  s.loops_valid = false;
  s.points_dirty = true;
}

void Scene::sync(Replay& r, bool show_step) {
  Impl& s = *impl_;
  const std::size_t upto = r.triangleEvents();
  if (upto < s.synced) restart();
  for (std::size_t n = s.synced; n < upto; ++n) {
    const TriangleInfo& info = s.rec.triangles[n];
    vtkIdType ids[3] = {0, 0, 0};
    if (r.alive(n))
      for (int k = 0; k < 3; ++k) ids[k] = info.tri[k];
    Chunk& c = s.chunk(n / kChunk);
    c.polys->InsertNextCell(3, ids);
    c.order->InsertNextValue(static_cast<float>(n));
    c.component->InsertNextValue(static_cast<float>(info.component % kPalette));
    c.quality->InsertNextValue(info.min_angle);
    c.dirty = true;
  }
  for (const std::size_t n : r.takeRemovals())
    if (n < s.synced) {
      // A removed triangle becomes a degenerate cell, so cell ids stay triangle numbers.
      const vtkIdType ids[3] = {0, 0, 0};
      Chunk& c = s.chunk(n / kChunk);
      c.polys->ReplaceCellAtId(static_cast<vtkIdType>(n % kChunk), 3, ids);
      c.dirty = true;
    }
  s.synced = upto;
  for (auto& c : s.chunks) c->upload();

  if (r.points_changed) s.points_dirty = true;
  r.points_changed = false;
  s.rebuildPoints(r);

  const bool finished = r.finished();
  if (r.edges_changed && !finished) {
    setLines(s.front, r.front());
    setLines(s.boundary, r.boundary());
    r.edges_changed = false;
  }
  s.front.show(s.opt.front && !finished);
  s.boundary.show(s.opt.front && !finished);
  if (finished && !s.loops_valid) {
    std::vector<Tri> alive;
    alive.reserve(r.triangles());
    for (std::size_t n = 0; n < s.rec.triangles.size(); ++n)
      if (r.alive(n)) alive.push_back(s.rec.triangles[n].tri);
    const BoundaryLoops found = boundaryLoops(alive);
    auto cells = make<vtkCellArray>();
    for (const auto& loop : found.loops) {
      cells->InsertNextCell(static_cast<vtkIdType>(loop.size() + 1));
      for (int v : loop) cells->InsertCellPoint(v);
      cells->InsertCellPoint(loop.front());
    }
    s.loops.data->SetLines(cells);
    s.loops_valid = true;
  }
  s.loops.show(finished && s.opt.front);

  const std::size_t applied = r.applied();
  const std::size_t seeds = static_cast<std::size_t>(
      std::lower_bound(s.seed_events.begin(), s.seed_events.end(), applied,
                       [](const auto& se, std::size_t a) { return se.first < a; }) -
      s.seed_events.begin());
  if (seeds != s.seeds_drawn) {
    auto cells = make<vtkCellArray>();
    for (std::size_t k = 0; k < seeds; ++k) {
      const Tri& t = s.seed_events[k].second;
      const vtkIdType ids[4] = {t[0], t[1], t[2], t[0]};
      cells->InsertNextCell(4, ids);
    }
    s.seeds.data->SetLines(cells);
    s.seeds_drawn = seeds;
  }
  s.syncStep(r, show_step);
}

void Scene::setColouring(Colouring c) {
  impl_->colouring = c;
  impl_->applyColouring();
}

Colouring Scene::colouring() const {
  return impl_->colouring;
}

PointsMode Scene::cyclePoints() {
  PointsMode& m = impl_->opt.points;
  m = m == PointsMode::Unused ? PointsMode::All
      : m == PointsMode::All  ? PointsMode::Off
                              : PointsMode::Unused;
  impl_->points_dirty = true;
  return m;
}

bool Scene::toggleFront() {
  return impl_->opt.front = !impl_->opt.front;
}

bool Scene::toggleEdges() {
  impl_->opt.edges = !impl_->opt.edges;
  impl_->mesh_property->SetEdgeVisibility(impl_->opt.edges ? 1 : 0);
  return impl_->opt.edges;
}

bool Scene::toggleHelp() {
  impl_->help_visible = !impl_->help_visible;
  impl_->help->SetVisibility(impl_->help_visible ? 1 : 0);
  return impl_->help_visible;
}

void Scene::resetView() {
  impl_->setupCamera();
}

void Scene::setStatus(const std::string& text) {
  impl_->status->SetInput(text.c_str());
}

void Scene::setStepText(const std::string& text) {
  impl_->step->SetInput(text.c_str());
}

void Scene::render() {
  impl_->win->Render();
}

std::string Scene::writePNG(const std::string& path) {
  Impl& s = *impl_;
  s.win->Render();
  auto grab = make<vtkWindowToImageFilter>();
  grab->SetInput(s.win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff(); // just rendered: one frame per image is enough
  grab->Update();
  auto writer = make<vtkPNGWriter>();
  writer->SetFileName(path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0) return "cannot write '" + path + "'";
  return {};
}

void Scene::run(int period_ms, std::function<bool()> tick,
                std::function<bool(const std::string&, bool)> key) {
  Impl& s = *impl_;
  vtkRenderWindowInteractor* iren = s.win->GetInteractor();
  if (!iren) return;
  s.style->key = std::move(key);
  s.tick = std::move(tick);
  auto callback = make<vtkCallbackCommand>();
  callback->SetCallback(&Impl::onTimer);
  callback->SetClientData(&s);
  const unsigned long observer = iren->AddObserver(vtkCommand::TimerEvent, callback);
  s.timer_id = iren->CreateRepeatingTimer(static_cast<unsigned long>(std::max(1, period_ms)));
  s.viewer->spin();
  iren->DestroyTimer(s.timer_id);
  iren->RemoveObserver(observer);
  s.timer_id = -1;
}

void Scene::injectKey(const std::string& keysym) {
  vtkRenderWindowInteractor* iren = impl_->win->GetInteractor();
  if (!iren) return;
  const char code = keysym.size() == 1 ? keysym[0] : keysym == "space" ? ' ' : '\0';
  iren->SetKeyEventInformation(0, 0, code, 1, keysym.c_str());
  iren->InvokeEvent(vtkCommand::KeyPressEvent, nullptr);
  iren->InvokeEvent(vtkCommand::CharEvent, nullptr);
  iren->InvokeEvent(vtkCommand::KeyReleaseEvent, nullptr);
}

void Scene::quit() {
  impl_->viewer->close();
}

} // namespace pcl_ipd_viewer
