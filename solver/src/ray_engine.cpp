// The one wrapper around Embree 3: device, scene and every ray the solver casts.
#include "lightwell/form_factors.h"

#include "lightwell/sampling.h"
#include "lw_parallel.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace lw {

namespace {

// ε bounds (m): below 1 µm float rounding of room-sized scenes starts to matter; above
// 1 mm the offset would visibly open corners.
constexpr double kEpsilonMin_m = 1e-6;
constexpr double kEpsilonMax_m = 1e-3;
// Never closer than this many float ulps of the largest coordinate: Embree works in float.
constexpr double kEpsilonUlps = 64;
// Visibility rays stop this fraction short of the far end: a few float ulps of t = 1. The
// far end is already ε in front of its own surface, so the ray cannot reach that; a longer
// gap (10⁻⁴ of the length, before) let rays to points within it of a wall end before the
// wall, and light leaked through walls drawn back to back between two rooms.
constexpr float kShadowEpsilon = 1e-6f;
// A ray through glazing whose throughput falls below this counts as blocked, and stops.
constexpr double kMinThroughput = 1e-6;
// Panes one ray may cross; a ray that meets more counts as blocked.
constexpr int kMaxPanes = 16;

const char *error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error";
}

struct alignas(64) RayCounter {
  std::uint64_t n = 0;
};

// The context of one occlusion ray through glazing: Embree hands it to the filter below.
struct GlazingContext {
  RTCIntersectContext context;  // first, so that Embree's pointer to it is one to this
  const float *tau_n = nullptr;  // per patch: normal transmittance, 0 = opaque
  double throughput = 1;
  // Where the panes already counted were crossed (ray parameter t). A hit within dt of one
  // is the same crossing: the ray through a shared edge or corner of a pane's patches, a
  // primitive that the BVH splits over several leaves, or a duplicate face.
  float crossed[kMaxPanes];
  int panes = 0;
  float dt = 0;
};

// Occlusion filter of the patch geometry, set only when the mesh has glazing: a hit on a
// pane multiplies the ray's throughput by the pane's transmittance at the ray's angle and
// is rejected, so that traversal goes on; a hit on an opaque patch stands. The order in
// which Embree reports hits does not matter: the product commutes.
void glazing_filter(const RTCFilterFunctionNArguments *args) {
  auto *ctx = reinterpret_cast<GlazingContext *>(args->context);
  for (unsigned k = 0; k < args->N; ++k) {
    if (args->valid[k] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, k);
    const float tau = ctx->tau_n[prim];
    if (!(tau > 0)) continue;  // opaque
    const float t = RTCRayN_tfar(args->ray, args->N, k);  // the hit's, during the filter
    bool seen = false;
    for (int c = 0; c < ctx->panes; ++c) seen |= std::abs(ctx->crossed[c] - t) <= ctx->dt;
    if (seen) {
      args->valid[k] = 0;
      continue;
    }
    if (ctx->panes == kMaxPanes) continue;  // too many panes: blocked
    ctx->crossed[ctx->panes++] = t;
    const double dx = RTCRayN_dir_x(args->ray, args->N, k), dy = RTCRayN_dir_y(args->ray, args->N, k),
                 dz = RTCRayN_dir_z(args->ray, args->N, k);
    const double gx = RTCHitN_Ng_x(args->hit, args->N, k), gy = RTCHitN_Ng_y(args->hit, args->N, k),
                 gz = RTCHitN_Ng_z(args->hit, args->N, k);
    const double dd = dx * dx + dy * dy + dz * dz, gg = gx * gx + gy * gy + gz * gz;
    const double cos_t = dd > 0 && gg > 0 ? (dx * gx + dy * gy + dz * gz) / std::sqrt(dd * gg) : 0.0;
    ctx->throughput *= std::min(1.0, double(tau) * clear_glass_angular_factor(cos_t));
    if (ctx->throughput < kMinThroughput) continue;  // too little gets through: blocked
    args->valid[k] = 0;
  }
}

}  // namespace

struct RayEngine::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Options options;
  // ε (m): the largest offset anywhere in the scene (epsilon_m()), and the relative one; the
  // offset at a point is eps(p), which grows with its distance from the origin.
  double epsilon = 0, relative_epsilon = 0, diagonal = 0;
  // Embree holds floats relative to the centre of the scene's bounds, so that a model
  // georeferenced 10⁵–10⁶ m from the origin keeps the precision of one at the origin.
  Vec3 origin{0, 0, 0};
  std::size_t patches = 0;
  struct Triangle {
    Vec3 v[3], normal;
  };
  std::vector<Triangle> triangles;  // for cast_random_segments
  std::vector<float> tau_n;  // per patch, when any patch is glazing: normal transmittance
  // Per-thread counters: an atomic shared by all threads would bounce a cache line per ray.
  mutable tbb::enumerable_thread_specific<RayCounter, tbb::cache_aligned_allocator<RayCounter>,
                                          tbb::ets_key_per_instance>
      counters;
  // The first error Embree reported, kept so that the wrapper can throw it from C++ code
  // (throwing through Embree's own frames from the callback is not safe).
  std::mutex error_mutex;
  std::string first_error;

  static void on_error(void *user, RTCError code, const char *message) {
    auto *self = static_cast<Impl *>(user);
    std::fprintf(stderr, "lightwell: Embree error: %s: %s\n", error_name(code), message ? message : "");
    std::lock_guard<std::mutex> lock(self->error_mutex);
    if (self->first_error.empty())
      self->first_error = std::string(error_name(code)) + ": " + (message ? message : "");
  }

  void check(const char *what) {
    std::string err;
    {
      std::lock_guard<std::mutex> lock(error_mutex);
      err = first_error;
    }
    if (err.empty() && device) {
      const RTCError code = rtcGetDeviceError(device);
      if (code != RTC_ERROR_NONE) err = error_name(code);
    }
    if (!err.empty()) throw std::runtime_error(std::string("ray engine: ") + what + ": " + err);
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void count(std::uint64_t n) const { counters.local().n += n; }

  // The offset at p: the relative ε, but never below 64 float ulps of p's own coordinates.
  // Local, not the scene's largest coordinate: a ground plane 5,000 km across must not push
  // the rays of a room at its centre 38 m off their walls.
  double eps(const Vec3 &p) const {
    return std::max(relative_epsilon, kEpsilonUlps * double(FLT_EPSILON) * (p - origin).cwiseAbs().maxCoeff());
  }

  // One occlusion ray between already offset ends: the fraction of light that passes.
  double transmitted(const Vec3 &o, const Vec3 &e) const { return occlusion(o, e - o, 1.0f - kShadowEpsilon); }

  // One occlusion ray from o along d (its t in units of |d|) up to tfar.
  double occlusion(const Vec3 &o, const Vec3 &d, float tfar) const {
    GlazingContext ctx;
    rtcInitIntersectContext(&ctx.context);
    ctx.tau_n = tau_n.data();
    const double length = d.norm();
    ctx.dt = length > 0 ? float(std::max(eps(o) / length, 1e-6)) : 1.0f;  // ε along the ray
    RTCRay ray;
    ray.org_x = float(o.x() - origin.x());
    ray.org_y = float(o.y() - origin.y());
    ray.org_z = float(o.z() - origin.z());
    ray.dir_x = float(d.x());
    ray.dir_y = float(d.y());
    ray.dir_z = float(d.z());
    ray.tnear = 0.0f;
    ray.tfar = tfar;
    ray.time = 0.0f;
    ray.mask = 0xffffffffu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene, &ctx.context, &ray);
    return ray.tfar >= 0.0f ? ctx.throughput : 0.0;  // Embree sets tfar = -inf on a hit
  }
};

RayEngine::RayEngine(const PatchMesh &mesh) : RayEngine(mesh, Options{}) {}

RayEngine::RayEngine(const PatchMesh &mesh, Options options) : RayEngine(mesh, std::vector<Material>{}, options) {}

RayEngine::RayEngine(const PatchMesh &mesh, const std::vector<Material> &materials)
    : RayEngine(mesh, materials, Options{}) {}

RayEngine::RayEngine(const PatchMesh &mesh, const std::vector<Material> &materials, Options options)
    : impl_(std::make_unique<Impl>()) {
  Impl &m = *impl_;
  m.options = options;
  m.patches = mesh.size();
  m.triangles.reserve(mesh.size());
  for (const Patch &p : mesh.patches()) m.triangles.push_back({{p.v[0], p.v[1], p.v[2]}, p.normal});
  bool glazing = false;
  for (const Patch &p : mesh.patches())
    glazing |= p.material >= 0 && std::size_t(p.material) < materials.size() && materials[std::size_t(p.material)].thin_glazing();
  if (glazing) {
    m.tau_n.assign(mesh.size(), 0.0f);
    for (std::size_t i = 0; i < mesh.size(); ++i) {
      const int mat = mesh[i].material;
      if (mat >= 0 && std::size_t(mat) < materials.size())
        m.tau_n[i] = float(glazing_transmittance(materials[std::size_t(mat)], 1.0));
    }
  }

  m.device = rtcNewDevice(nullptr);
  if (!m.device)
    throw std::runtime_error(std::string("ray engine: cannot create an Embree device: ") +
                             error_name(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(m.device, &Impl::on_error, &m);

  m.scene = rtcNewScene(m.device);
  m.check("rtcNewScene");
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(m.scene, options.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);

  Eigen::AlignedBox3d box;
  for (const Patch &p : mesh.patches())
    for (const Vec3 &v : p.v) box.extend(v);
  if (!mesh.patches().empty()) m.origin = box.center();
  double max_coord = 0;  // relative to the origin
  for (const Patch &p : mesh.patches())
    for (const Vec3 &v : p.v) max_coord = std::max(max_coord, (v - m.origin).cwiseAbs().maxCoeff());

  if (!mesh.patches().empty()) {
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    m.check("rtcNewGeometry");
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    const std::size_t n = mesh.size();
    // Three vertices of its own per patch: primitive i is patch i, with no index to share.
    auto *vb = static_cast<float *>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
    auto *ib = static_cast<unsigned *>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      m.check("rtcSetNewGeometryBuffer");
      throw std::runtime_error("ray engine: cannot allocate geometry buffers");
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Patch &p = mesh[i];
      for (int k = 0; k < 3; ++k) {
        vb[9 * i + 3 * k + 0] = float(p.v[k].x() - m.origin.x());
        vb[9 * i + 3 * k + 1] = float(p.v[k].y() - m.origin.y());
        vb[9 * i + 3 * k + 2] = float(p.v[k].z() - m.origin.z());
        ib[3 * i + k] = unsigned(3 * i + k);
      }
    }
    if (!m.tau_n.empty()) rtcSetGeometryOccludedFilterFunction(geom, &glazing_filter);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(m.scene, geom, 0);
    rtcReleaseGeometry(geom);
    m.check("geometry");
  }
  rtcCommitScene(m.scene);
  m.check("rtcCommitScene");

  m.diagonal = mesh.patches().empty() ? 0.0 : box.diagonal().norm();
  m.relative_epsilon = std::clamp(options.epsilon_relative * m.diagonal, kEpsilonMin_m, kEpsilonMax_m);
  m.epsilon = std::max(m.relative_epsilon, kEpsilonUlps * double(FLT_EPSILON) * max_coord);
}

RayEngine::~RayEngine() = default;

double RayEngine::epsilon_m() const { return impl_->epsilon; }
double RayEngine::scene_diagonal_m() const { return impl_->diagonal; }

double RayEngine::visibility(const Vec3 &p, const Vec3 &n_p, const Vec3 &q, const Vec3 &n_q) const {
  impl_->count(1);
  return impl_->transmitted(p + impl_->eps(p) * n_p, q + impl_->eps(q) * n_q);
}

int RayEngine::visibility_many(const Vec3 *p, const Vec3 &n_p, const Vec3 *q, const Vec3 &n_q, int count,
                               float *vis) const {
  if (count <= 0) return 0;
  impl_->count(std::uint64_t(count));
  int seen = 0;
  for (int k = 0; k < count; ++k) {
    vis[k] = float(impl_->transmitted(p[k] + impl_->eps(p[k]) * n_p, q[k] + impl_->eps(q[k]) * n_q));
    seen += vis[k] > 0;
  }
  return seen;
}

double RayEngine::visibility_towards(const Vec3 &p, const Vec3 &n_p, const Vec3 &dir) const {
  impl_->count(1);
  return impl_->occlusion(p + impl_->eps(p) * n_p, dir, std::numeric_limits<float>::infinity());
}

double RayEngine::patch_transmittance(int i) const {
  if (impl_->tau_n.empty() || i < 0 || std::size_t(i) >= impl_->tau_n.size()) return 0.0;
  return impl_->tau_n[std::size_t(i)];
}

bool RayEngine::has_glazing() const { return !impl_->tau_n.empty(); }

RayEngine::Hit RayEngine::intersect(const Vec3 &o, const Vec3 &d, double tmin, double tmax) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = float(o.x() - impl_->origin.x());
  rh.ray.org_y = float(o.y() - impl_->origin.y());
  rh.ray.org_z = float(o.z() - impl_->origin.z());
  rh.ray.dir_x = float(d.x());
  rh.ray.dir_y = float(d.y());
  rh.ray.dir_z = float(d.z());
  rh.ray.tnear = float(std::max(tmin, 0.0));
  rh.ray.tfar = tmax >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                                  : float(tmax);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.patch = int(rh.hit.primID);
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return hit;
}

std::uint64_t RayEngine::rays_cast() const {
  std::uint64_t total = 0;
  for (const RayCounter &c : impl_->counters) total += c.n;
  return total;
}

std::uint64_t RayEngine::cast_random_segments(std::uint64_t n, std::uint64_t seed) const {
  const Impl &m = *impl_;
  if (m.patches == 0 || n == 0) return 0;
  constexpr std::uint64_t kBlock = 4096;  // rays per independently seeded block
  const std::uint64_t blocks = (n + kBlock - 1) / kBlock;
  return lw::par::parallel_reduce(
      tbb::blocked_range<std::uint64_t>(0, blocks), std::uint64_t(0),
      [&](const tbb::blocked_range<std::uint64_t> &r, std::uint64_t seen) {
        for (std::uint64_t b = r.begin(); b != r.end(); ++b) {
          detail::Rng rng(detail::hash3(seed, b, 0x5e97e475ull));
          const std::uint64_t end = std::min(n, (b + 1) * kBlock);
          for (std::uint64_t k = b * kBlock; k < end; ++k) {
            const Impl::Triangle &a = m.triangles[rng.next() % m.patches];
            const Impl::Triangle &c = m.triangles[rng.next() % m.patches];
            const Vec3 p = detail::square_to_triangle(a.v[0], a.v[1], a.v[2], rng.uniform(), rng.uniform());
            const Vec3 q = detail::square_to_triangle(c.v[0], c.v[1], c.v[2], rng.uniform(), rng.uniform());
            // Each end offset towards the other's side of its own plane.
            const Vec3 d = q - p;
            const Vec3 np = d.dot(a.normal) >= 0 ? a.normal : Vec3(-a.normal);
            const Vec3 nq = d.dot(c.normal) <= 0 ? c.normal : Vec3(-c.normal);
            seen += m.transmitted(p + m.eps(p) * np, q + m.eps(q) * nq) > 0 ? 1 : 0;
          }
        }
        return seen;
      },
      [](std::uint64_t x, std::uint64_t y) { return x + y; });
}

}  // namespace lw
