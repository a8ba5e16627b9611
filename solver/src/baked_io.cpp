// The baked solution file (solution.lwb): a versioned little-endian binary of everything
// `render` and `view` need, so that neither solves again.
#include "lightwell/radiosity.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace lw {

namespace {

constexpr char kMagic[8] = {'L', 'W', 'B', 'A', 'K', 'E', '0', '3'};
constexpr char kMagicV2[8] = {'L', 'W', 'B', 'A', 'K', 'E', '0', '2'};  // before the scene's up axis
constexpr char kMagicV1[8] = {'L', 'W', 'B', 'A', 'K', 'E', '0', '1'};  // before photometric luminaires
constexpr std::uint64_t kMaxCount = 1ull << 32;  // guards against corrupt counts

class Writer {
public:
  void raw(const void *p, std::size_t n) { out_.write(static_cast<const char *>(p), std::streamsize(n)); }
  template <class T> void pod(const T &v) { raw(&v, sizeof v); }
  void count(std::size_t n) { pod(std::uint64_t(n)); }
  void str(const std::string &s) {
    count(s.size());
    raw(s.data(), s.size());
  }
  void vec(const Vec3 &v) { raw(v.data(), 24); }
  void rgb(const Rgb &v) { raw(v.data(), 24); }
  std::string take() { return out_.str(); }

private:
  std::ostringstream out_;
};

class Reader {
public:
  Reader(std::string data, std::string file) : data_(std::move(data)), file_(std::move(file)) {}
  void raw(void *p, std::size_t n) {
    if (n == 0) return;  // an empty table: no bytes, and memcpy may not be given its null data()
    if (n > data_.size() - pos_) fail("truncated file");
    std::memcpy(p, data_.data() + pos_, n);
    pos_ += n;
  }
  template <class T> T pod() {
    T v;
    raw(&v, sizeof v);
    return v;
  }
  std::size_t count() {
    const auto n = pod<std::uint64_t>();
    if (n > kMaxCount || n > data_.size()) fail("corrupt element count");
    return std::size_t(n);
  }
  std::string str() {
    std::string s(count(), '\0');
    raw(s.data(), s.size());
    return s;
  }
  Vec3 vec() {
    Vec3 v;
    raw(v.data(), 24);
    return v;
  }
  Rgb rgb() {
    Rgb v;
    raw(v.data(), 24);
    return v;
  }
  [[noreturn]] void fail(const std::string &what) const {
    throw InputError(file_, "byte " + std::to_string(pos_), what + " (not a lightwell baked solution?)");
  }
  bool done() const { return pos_ == data_.size(); }

private:
  std::string data_, file_;
  std::size_t pos_ = 0;
};

}  // namespace

BakedSolution bake(const Scene &scene, const PatchMesh &input, const RadiositySolution &sol) {
  const PatchMesh &mesh = sol.patches(input);
  BakedSolution b;
  b.scene_name = scene.name;
  b.materials = scene.materials;
  b.lights = scene.lights;
  b.views = scene.views;
  b.up = scene.up;
  const OMesh &m = mesh.mesh();
  for (auto v : m.vertices()) {
    const auto &p = m.point(v);
    b.vertices_m.emplace_back(p[0], p[1], p[2]);
  }
  for (const Patch &p : mesh.patches()) {
    b.faces.push_back({p.vertex[0], p.vertex[1], p.vertex[2]});  // in the order of p.v
    b.face_material.push_back(p.material);
    b.face_surface.push_back(p.surface);
  }
  b.face_radiosity = sol.radiosity;
  b.face_emission = sol.emission;
  b.face_irradiance_lx = sol.irradiance_lx;
  b.vertex_radiosity = sol.vertex_radiosity;
  return b;
}

void write_baked(const std::string &path, const BakedSolution &b) {
  Writer w;
  w.raw(kMagic, 8);
  w.str(b.scene_name);
  w.count(b.materials.size());
  for (const auto &m : b.materials) {
    w.str(m.name);
    w.rgb(m.diffuse);
    w.rgb(m.emission_lm_m2);
    w.rgb(m.specular);
    w.pod(m.phong_exponent);
    w.rgb(m.transmittance);
    w.pod(m.ior);
  }
  // The luminaires' photometry, each file once, then the lights that use it.
  std::vector<const Photometry *> tables;
  for (const auto &l : b.lights)
    if (l.photometry && std::find(tables.begin(), tables.end(), l.photometry.get()) == tables.end())
      tables.push_back(l.photometry.get());
  w.count(tables.size());
  for (const Photometry *p : tables) {
    w.str(p->file);
    w.pod(std::int32_t(p->opening.shape));
    w.pod(p->opening.length_m);
    w.pod(p->opening.width_m);
    w.pod(p->opening.height_m);
    for (const auto *v : {&p->c_deg, &p->gamma_deg, &p->candela_cd}) {
      w.count(v->size());
      w.raw(v->data(), v->size() * sizeof(double));
    }
  }
  w.count(b.lights.size());
  for (const auto &l : b.lights) {
    w.str(l.name);
    w.vec(l.position_m);
    w.pod(l.intensity_cd);
    w.rgb(l.color);
    w.pod(std::int32_t(l.distribution));
    w.vec(l.axis);
    w.vec(l.c0);
    w.pod(l.intensity_scale);
    w.pod(l.maintenance_factor);
    w.pod(std::int32_t(l.interpolation));
    w.pod(std::int32_t(l.photometry ? std::find(tables.begin(), tables.end(), l.photometry.get()) - tables.begin() : -1));
    w.str(l.photometry_file);
  }
  w.count(b.views.size());
  for (const auto &v : b.views) {
    w.str(v.name);
    w.vec(v.eye_m);
    w.vec(v.look_at_m);
    w.vec(v.up);
    w.pod(v.vfov_deg);
    w.pod(std::int32_t(v.width));
    w.pod(std::int32_t(v.height));
    w.pod(std::int32_t(v.spp));
  }
  w.vec(b.up);
  w.count(b.vertices_m.size());
  for (std::size_t i = 0; i < b.vertices_m.size(); ++i) {
    w.vec(b.vertices_m[i]);
    w.rgb(b.vertex_radiosity[i]);
  }
  w.count(b.faces.size());
  for (std::size_t i = 0; i < b.faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) w.pod(std::int32_t(b.faces[i][k]));
    w.pod(std::int32_t(b.face_material[i]));
    w.pod(std::int32_t(b.face_surface[i]));
    w.rgb(b.face_radiosity[i]);
    w.rgb(b.face_emission[i]);
    w.rgb(b.face_irradiance_lx[i]);
  }
  write_file_atomic(path, w.take());
}

BakedSolution read_baked(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  Reader r(ss.str(), path);
  char magic[8];
  r.raw(magic, 8);
  const bool v1 = std::memcmp(magic, kMagicV1, 8) == 0, v2 = std::memcmp(magic, kMagicV2, 8) == 0;
  if (!v1 && !v2 && std::memcmp(magic, kMagic, 8) != 0) r.fail("wrong magic number");
  BakedSolution b;
  b.scene_name = r.str();
  b.materials.resize(r.count());
  for (auto &m : b.materials) {
    m.name = r.str();
    m.diffuse = r.rgb();
    m.emission_lm_m2 = r.rgb();
    m.specular = r.rgb();
    m.phong_exponent = r.pod<double>();
    m.transmittance = r.rgb();
    m.ior = r.pod<double>();
  }
  std::vector<std::shared_ptr<const Photometry>> tables(v1 ? 0 : r.count());
  for (auto &t : tables) {
    Photometry p;
    p.file = r.str();
    const auto shape = r.pod<std::int32_t>();
    if (shape < 0 || shape > 2) r.fail("bad luminous opening");
    p.opening.shape = LuminousOpening::Shape(shape);
    p.opening.length_m = r.pod<double>();
    p.opening.width_m = r.pod<double>();
    p.opening.height_m = r.pod<double>();
    for (auto *v : {&p.c_deg, &p.gamma_deg, &p.candela_cd}) {
      v->resize(r.count());
      r.raw(v->data(), v->size() * sizeof(double));
    }
    auto rising = [](const std::vector<double> &a) {
      return std::adjacent_find(a.begin(), a.end(), [](double x, double y) { return !(x < y); }) == a.end();
    };
    if (p.c_deg.empty() || p.gamma_deg.empty() || p.candela_cd.size() != p.c_deg.size() * p.gamma_deg.size() ||
        !rising(p.c_deg) || !rising(p.gamma_deg) ||
        std::any_of(p.candela_cd.begin(), p.candela_cd.end(), [](double v) { return !(v >= 0 && v < 1e30); }))
      r.fail("bad photometry table");
    p.finish();
    t = std::make_shared<const Photometry>(std::move(p));
  }
  b.lights.resize(r.count());
  for (auto &l : b.lights) {
    l.name = r.str();
    l.position_m = r.vec();
    l.intensity_cd = r.pod<double>();
    l.color = r.rgb();
    const auto d = r.pod<std::int32_t>();
    if (d < 0 || d > 2 || (v1 && d > 1)) r.fail("bad light distribution");
    l.distribution = LightDistribution(d);
    l.axis = r.vec();
    if (v1) continue;
    l.c0 = r.vec();
    l.intensity_scale = r.pod<double>();
    l.maintenance_factor = r.pod<double>();
    const auto interp = r.pod<std::int32_t>();
    if (interp < 0 || interp > 1) r.fail("bad luminaire interpolation");
    l.interpolation = Interpolation(interp);
    const auto t = r.pod<std::int32_t>();
    if (t < -1 || t >= std::int32_t(tables.size()) || (t < 0) != (l.distribution != LightDistribution::Photometric))
      r.fail("bad luminaire photometry index");
    if (t >= 0) l.photometry = tables[std::size_t(t)];
    l.photometry_file = r.str();
  }
  b.views.resize(r.count());
  for (auto &v : b.views) {
    v.name = r.str();
    v.eye_m = r.vec();
    v.look_at_m = r.vec();
    v.up = r.vec();
    v.vfov_deg = r.pod<double>();
    v.width = r.pod<std::int32_t>();
    v.height = r.pod<std::int32_t>();
    v.spp = r.pod<std::int32_t>();
  }
  if (!v1 && !v2) {
    b.up = r.vec();
    if (!(std::abs(b.up.norm() - 1) < 1e-6)) r.fail("bad up axis");
  }
  const std::size_t nv = r.count();
  b.vertices_m.resize(nv);
  b.vertex_radiosity.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    b.vertices_m[i] = r.vec();
    b.vertex_radiosity[i] = r.rgb();
  }
  const std::size_t nf = r.count();
  b.faces.resize(nf);
  b.face_material.resize(nf);
  b.face_surface.resize(nf);
  b.face_radiosity.resize(nf);
  b.face_emission.resize(nf);
  b.face_irradiance_lx.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      b.faces[i][k] = r.pod<std::int32_t>();
      if (b.faces[i][k] < 0 || std::size_t(b.faces[i][k]) >= nv) r.fail("face refers to a missing vertex");
    }
    b.face_material[i] = r.pod<std::int32_t>();
    if (b.face_material[i] < 0 || std::size_t(b.face_material[i]) >= b.materials.size())
      r.fail("face refers to a missing material");
    b.face_surface[i] = r.pod<std::int32_t>();
    b.face_radiosity[i] = r.rgb();
    b.face_emission[i] = r.rgb();
    b.face_irradiance_lx[i] = r.rgb();
  }
  if (!r.done()) r.fail("trailing bytes");
  return b;
}

PatchMesh patch_mesh_of(const BakedSolution &b) {
  std::vector<InputTriangle> tris(b.faces.size());
  for (std::size_t i = 0; i < b.faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) tris[i].p[k] = b.vertices_m[std::size_t(b.faces[i][k])];
    tris[i].surface = b.face_surface[i];
    tris[i].material = b.face_material[i];
  }
  PatchMesh m = PatchMesh::from_triangles(tris);
  if (m.size() != tris.size())
    throw std::runtime_error("baked solution: " + std::to_string(tris.size() - m.size()) +
                             " faces are degenerate; the file does not come from lightwell solve");
  return m;
}

}  // namespace lw
