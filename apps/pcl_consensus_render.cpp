/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_render MESH.ply [MESH2.ply ...] OUT.png [options]
 *
 * Renders meshes to a PNG with VTK offscreen, several meshes side by side under one
 * shared camera (so the same region of two reconstructions can be compared). Faces keep
 * the colours pcl_consensus_mesh --color-by wrote (PLY face red/green/blue); meshes
 * without face colours are drawn in one neutral colour. Back faces are dark red, so faces
 * oriented against their neighbours and holes (background shows through) both stand out.
 * Needs an OpenGL context: on a machine without a display run it under `xvfb-run -a`.
 *
 *   --size WxH            image size in pixels, per mesh (default 800x800)
 *   --view AZ,EL          camera azimuth and elevation in degrees about the focal point,
 *                         from the front view along −z (default 0,0)
 *   --focus X,Y,Z         focal point in mesh units (default: centre of the first mesh)
 *   --zoom Z              zoom factor after fitting the first mesh (default 1)
 *   --labels "a;b;..."    one caption per mesh, separated by semicolons
 *   --edges               draw triangle edges (for close-ups)
 *   --plain               one neutral colour even where the file has face colours
 *
 * Exit codes: 0 ok; 2 bad usage; 3 unreadable mesh.
 */
#include "version_option.h"
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkNew.h>
#include <vtkPLYReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct RenderOptions
{
  std::vector<std::string> meshes;
  std::string output;
  int width = 800, height = 800;
  double azimuth = 0.0, elevation = 0.0, zoom = 1.0;
  bool has_focus = false;
  double focus[3] = {0.0, 0.0, 0.0};
  std::vector<std::string> labels;
  bool edges = false;
  bool plain = false; ///< ignore face colours: compare shapes, not scores
};

/** Parses "a,b,c" into exactly \a n numbers. */
bool
parseNumbers(const std::string& text, std::size_t n, double* out)
{
  std::stringstream s(text);
  std::string item;
  std::size_t i = 0;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    if (i == n || item.empty())
      return false;
    out[i++] = std::strtod(item.c_str(), &end);
    if (*end != '\0')
      return false;
  }
  return i == n;
}

int
usage(const char* why)
{
  std::fprintf(stderr,
               "pcl_consensus_render: %s\nusage: pcl_consensus_render MESH.ply "
               "[MESH2.ply ...] OUT.png [--size WxH] [--view AZ,EL] [--focus X,Y,Z] "
               "[--zoom Z] [--labels \"a;b\"] [--edges] [--plain] [--version]\n",
               why);
  return 2;
}

bool
parse(int argc, char** argv, RenderOptions& o, std::string& error)
{
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    double v[3];
    if (a == "--size" && has_value) {
      const std::string s = argv[++i];
      const auto x = s.find('x');
      if (x == std::string::npos || !parseNumbers(s.substr(0, x), 1, v)
          || !parseNumbers(s.substr(x + 1), 1, v + 1) || v[0] < 16 || v[1] < 16
          || v[0] > 8192 || v[1] > 8192) {
        error = "'" + s + "' for --size (expected WxH, 16..8192)";
        return false;
      }
      o.width = static_cast<int>(v[0]);
      o.height = static_cast<int>(v[1]);
    } else if (a == "--view" && has_value) {
      if (!parseNumbers(argv[++i], 2, v)) {
        error = std::string("'") + argv[i] + "' for --view (expected AZ,EL)";
        return false;
      }
      o.azimuth = v[0];
      o.elevation = v[1];
    } else if (a == "--focus" && has_value) {
      if (!parseNumbers(argv[++i], 3, o.focus)) {
        error = std::string("'") + argv[i] + "' for --focus (expected X,Y,Z)";
        return false;
      }
      o.has_focus = true;
    } else if (a == "--zoom" && has_value) {
      if (!parseNumbers(argv[++i], 1, v) || !(v[0] > 0.0)) {
        error = std::string("'") + argv[i] + "' for --zoom (expected > 0)";
        return false;
      }
      o.zoom = v[0];
    } else if (a == "--labels" && has_value) {
      std::stringstream s(argv[++i]);
      for (std::string label; std::getline(s, label, ';');)
        o.labels.push_back(label);
    } else if (a == "--edges")
      o.edges = true;
    else if (a == "--plain")
      o.plain = true;
    else if (!a.empty() && a[0] == '-') {
      error = "unknown option " + a;
      return false;
    } else
      files.push_back(a);
  }
  if (files.size() < 2) {
    error = "need at least one MESH.ply and OUT.png";
    return false;
  }
  o.output = files.back();
  files.pop_back();
  o.meshes = files;
  if (!o.labels.empty() && o.labels.size() != o.meshes.size()) {
    error = "--labels needs one label per mesh";
    return false;
  }
  return true;
}

/** An actor for \a mesh: face colours as they are, flat shading from the face normals
 * (the file's vertex normals are dropped so that shading shows the triangles). */
vtkSmartPointer<vtkActor>
meshActor(vtkPolyData* mesh, bool edges, bool plain)
{
  mesh->GetPointData()->SetNormals(nullptr);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(mesh);
  vtkDataArray* rgb = mesh->GetCellData()->GetScalars();
  if (!rgb)
    rgb = mesh->GetCellData()->GetArray("RGB");
  if (!plain && rgb && rgb->GetNumberOfComponents() >= 3) {
    mesh->GetCellData()->SetScalars(rgb);
    mapper->SetScalarModeToUseCellData();
    mapper->SetColorModeToDirectScalars();
    mapper->ScalarVisibilityOn();
  } else
    mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.85, 0.82, 0.72);
  actor->GetProperty()->SetInterpolationToFlat();
  actor->GetProperty()->SetAmbient(0.15);
  actor->GetProperty()->SetDiffuse(0.85);
  if (edges) {
    actor->GetProperty()->EdgeVisibilityOn();
    actor->GetProperty()->SetEdgeColor(0.15, 0.15, 0.15);
    actor->GetProperty()->SetLineWidth(1.0);
  }
  vtkNew<vtkProperty> back;
  back->SetColor(0.55, 0.08, 0.08);
  back->SetAmbient(0.3);
  actor->SetBackfaceProperty(back);
  return actor;
}

} // namespace

int
main(int argc, char** argv)
{
  if (pcl_consensus::apps::printVersionIfAsked(argc, argv, "pcl_consensus_render"))
    return 0;
  RenderOptions o;
  std::string error;
  if (!parse(argc, argv, o, error))
    return usage(error.c_str());

  const int n = static_cast<int>(o.meshes.size());
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(o.width * n, o.height);
  vtkNew<vtkCamera> camera;
  std::vector<vtkSmartPointer<vtkRenderer>> renderers;
  for (int i = 0; i < n; ++i) {
    const std::string& path = o.meshes[static_cast<std::size_t>(i)];
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "pcl_consensus_render: %s does not exist\n", path.c_str());
      return 3;
    }
    vtkNew<vtkPLYReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkPolyData* mesh = reader->GetOutput();
    if (!mesh || mesh->GetNumberOfPolys() == 0) {
      std::fprintf(stderr, "pcl_consensus_render: %s has no faces\n", path.c_str());
      return 3;
    }
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    renderer->SetViewport(static_cast<double>(i) / n, 0.0, static_cast<double>(i + 1) / n,
                          1.0);
    renderer->SetBackground(1.0, 1.0, 1.0);
    renderer->AddActor(meshActor(mesh, o.edges, o.plain));
    renderer->SetActiveCamera(camera); // one camera: the same region in every viewport
    if (!o.labels.empty()) {
      vtkNew<vtkTextActor> text;
      text->SetInput(o.labels[static_cast<std::size_t>(i)].c_str());
      text->GetTextProperty()->SetFontSize(std::max(12, o.height / 28));
      text->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
      text->GetTextProperty()->SetBackgroundColor(1.0, 1.0, 1.0);
      text->GetTextProperty()->SetBackgroundOpacity(0.8);
      // Viewport coordinates: display ones would all land in the first viewport.
      text->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
      text->GetPositionCoordinate()->SetValue(0.02, 0.02);
      renderer->AddActor2D(text);
    }
    window->AddRenderer(renderer);
    renderers.push_back(renderer);
  }

  // Fit the first mesh from the front (looking along −z, y up), then turn and zoom.
  camera->SetPosition(0.0, 0.0, 1.0);
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  camera->SetViewUp(0.0, 1.0, 0.0);
  renderers.front()->ResetCamera();
  if (o.has_focus) {
    double f[3], p[3];
    camera->GetFocalPoint(f);
    camera->GetPosition(p);
    camera->SetFocalPoint(o.focus);
    camera->SetPosition(o.focus[0] + p[0] - f[0], o.focus[1] + p[1] - f[1],
                        o.focus[2] + p[2] - f[2]);
  }
  camera->Azimuth(o.azimuth);
  camera->Elevation(o.elevation);
  camera->OrthogonalizeViewUp();
  camera->Zoom(o.zoom);
  for (auto& r : renderers)
    r->ResetCameraClippingRange();
  window->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> png;
  png->SetFileName(o.output.c_str());
  png->SetCompressionLevel(9); // README pictures: smallest file, speed is irrelevant
  png->SetInputConnection(grab->GetOutputPort());
  png->Write();
  if (png->GetErrorCode() != 0 || !std::filesystem::exists(o.output)) {
    std::fprintf(stderr, "pcl_consensus_render: cannot write %s\n", o.output.c_str());
    return 2;
  }
  return 0;
}
