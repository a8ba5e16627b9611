// The baked solution file (solution.lwb): a versioned little-endian binary of everything
// `render` and `view` need, so that neither solves again.
#include "lightwell/radiosity.h"

#include <cstring>
#include <fstream>
#include <sstream>

namespace lw {

namespace {

constexpr char kMagic[8] = {'L', 'W', 'B', 'A', 'K', 'E', '0', '1'};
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
    if (pos_ + n > data_.size()) fail("truncated file");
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
  w.count(b.lights.size());
  for (const auto &l : b.lights) {
    w.str(l.name);
    w.vec(l.position_m);
    w.pod(l.intensity_cd);
    w.rgb(l.color);
    w.pod(std::int32_t(l.distribution));
    w.vec(l.axis);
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
  if (std::memcmp(magic, kMagic, 8) != 0) r.fail("wrong magic number");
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
  b.lights.resize(r.count());
  for (auto &l : b.lights) {
    l.name = r.str();
    l.position_m = r.vec();
    l.intensity_cd = r.pod<double>();
    l.color = r.rgb();
    const auto d = r.pod<std::int32_t>();
    if (d < 0 || d > 1) r.fail("bad light distribution");
    l.distribution = LightDistribution(d);
    l.axis = r.vec();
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
