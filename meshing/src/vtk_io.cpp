// VTK XML PolyData (.vtp) export of a patch mesh, and atomic file writes.
#include "lightwell/meshing.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

namespace lw {

namespace fs = std::filesystem;

namespace {

std::string temp_name_for(const std::string &path) {
  std::random_device rd;
  return path + ".tmp" + std::to_string(rd() % 1000000);
}

// Renames `tmp` onto `path`, or removes it and throws.
void commit_temp(const std::string &tmp, const std::string &path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

}  // namespace

void write_file_atomic(const std::string &path, const std::string &text) {
  const std::string tmp = temp_name_for(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + path);
    }
  }
  commit_temp(tmp, path);
}

namespace {

void write_polydata(const std::string &path, vtkPolyData *poly) {
  const std::string tmp = temp_name_for(path);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(poly);
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path);
  }
  commit_temp(tmp, path);
}

void add_array(vtkDataSetAttributes *attrs, const VtkArray &arr, vtkIdType count) {
  if (arr.values.size() != std::size_t(count) * std::size_t(arr.components))
    throw std::logic_error("VTK array " + arr.name + " has the wrong size");
  vtkNew<vtkDoubleArray> a;
  a->SetName(arr.name.c_str());
  a->SetNumberOfComponents(arr.components);
  a->SetNumberOfTuples(count);
  for (std::size_t i = 0; i < arr.values.size(); ++i) a->SetValue(vtkIdType(i), arr.values[i]);
  attrs->AddArray(a);
}

}  // namespace

void write_points_vtp(const std::string &path, const std::vector<Vec3> &pts, const std::vector<Vec3> &normals,
                      const std::vector<VtkArray> &point_arrays) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> verts;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const vtkIdType id = points->InsertNextPoint(pts[i].x(), pts[i].y(), pts[i].z());
    verts->InsertNextCell(1, &id);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  VtkArray n{"normal", 3, {}};
  for (const auto &v : normals) n.values.insert(n.values.end(), {v.x(), v.y(), v.z()});
  add_array(poly->GetPointData(), n, vtkIdType(pts.size()));
  poly->GetPointData()->SetActiveNormals("normal");
  for (const auto &a : point_arrays) add_array(poly->GetPointData(), a, vtkIdType(pts.size()));
  write_polydata(path, poly);
}

void write_patches_vtp(const std::string &path, const Scene &scene, const PatchMesh &pm,
                       const std::vector<VtkArray> &cell_arrays, const std::vector<VtkArray> &point_arrays) {
  const OMesh &m = pm.mesh();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(vtkIdType(m.n_vertices()));
  for (auto v : m.vertices()) {
    const auto &p = m.point(v);
    points->SetPoint(v.idx(), p[0], p[1], p[2]);
  }
  vtkNew<vtkCellArray> polys;
  for (auto f : m.faces()) {
    vtkIdType ids[3];
    int k = 0;
    for (auto v : m.fv_range(f)) ids[k++] = v.idx();
    polys->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);

  const vtkIdType n = vtkIdType(pm.size());
  auto int_array = [&](const char *name, auto get) {
    vtkNew<vtkIntArray> a;
    a->SetName(name);
    a->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, get(pm[i], int(i)));
    poly->GetCellData()->AddArray(a);
  };
  int_array("patch_id", [](const Patch &, int i) { return i; });
  int_array("surface_id", [](const Patch &p, int) { return p.surface; });
  int_array("material_id", [](const Patch &p, int) { return p.material; });
  int_array("region_id", [](const Patch &p, int) { return p.region; });
  const auto add = add_array;
  VtkArray area{"area_m2", 1, {}}, refl{"reflectance", 3, {}}, emis{"emission_lm_m2", 3, {}};
  for (const Patch &p : pm.patches()) {
    area.values.push_back(p.area_m2);
    const Material &mat = scene.materials[p.material];
    for (int c = 0; c < 3; ++c) {
      refl.values.push_back(mat.diffuse[c]);
      emis.values.push_back(mat.emission_lm_m2[c]);
    }
  }
  for (const VtkArray *a : {&area, &refl, &emis}) add(poly->GetCellData(), *a, n);
  for (const auto &a : cell_arrays) add(poly->GetCellData(), a, n);
  for (const auto &a : point_arrays) add(poly->GetPointData(), a, vtkIdType(m.n_vertices()));
  write_polydata(path, poly);
}

}  // namespace lw
