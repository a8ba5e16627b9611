// The vertex reconstruction (vertex_values, docs/render.md "Interpolation"): mean-preserving
// on each patch by least squares, so that the interpolated image is unbiased against the
// patches' own radiosities and agrees with final gather away from the surfaces' edges.
#include "cornell_reference.h"
#include "scene_builder.h"

#include "lightwell/meshing.h"
#include "lightwell/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace lw {
namespace {

using namespace lwtest;

// The patch means of a linear interpolant: (v0 + v1 + v2) / 3 on each patch.
std::vector<Rgb> patch_means(const PatchMesh &mesh, const std::vector<Rgb> &vertex) {
  std::vector<Rgb> out(mesh.size());
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    const Patch &p = mesh[i];
    out[i] = (vertex[std::size_t(p.vertex[0])] + vertex[std::size_t(p.vertex[1])] + vertex[std::size_t(p.vertex[2])]) / 3;
  }
  return out;
}

// A 2 × 1.5 m floor, meshed finely, with radiosity from a smooth field f(centroid).
struct Floor {
  Scene scene;
  PatchMesh mesh;
  explicit Floor(double max_edge_m) {
    const int mat = test::material(scene, "floor", Rgb(0.5, 0.5, 0.5));
    test::quad(scene, Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2, 0, -1.5), Vec3(0, 0, -1.5), Vec3(0, 1, 0),
               test::surface(scene, "floor"), mat);
    scene.meshing.max_edge_m = max_edge_m;
    mesh = mesh_scene(scene);
  }
};

TEST(Reconstruction, ReproducesALinearFieldExactly) {
  // A linear field's patch means are its values at the centroids; its vertex values satisfy
  // every patch's mean, and the curvature penalty does not see it: the fit must return it.
  const Floor f(0.2);
  ASSERT_GT(f.mesh.size(), 100u);
  auto field = [](const Vec3 &x) -> Rgb { return Rgb(10 + 3 * x.x(), 5 - 2 * x.z(), 1 + x.x() - x.z()); };
  std::vector<Rgb> B(f.mesh.size());
  for (std::size_t i = 0; i < B.size(); ++i) B[i] = field(f.mesh[i].centroid_m);
  const std::vector<Rgb> v = vertex_values(f.mesh, B);
  const OMesh &m = f.mesh.mesh();
  double worst = 0;
  for (auto vh : m.vertices()) {
    const auto &p = m.point(vh);
    const Rgb want = field(Vec3(p[0], p[1], p[2]));
    worst = std::max(worst, ((v[std::size_t(vh.idx())] - want) / want).abs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Reconstruction, PreservesEveryPatchMeanOfASmoothField) {
  // A curved field (a spot's cos⁴ fall-off, 50:1) on 0.1 m patches: each patch's
  // interpolated mean within 0.6 % of its own value (the least-squares fit gives up a little
  // at the peak for smoothness), and the area-weighted total exact. The old area-weighted
  // vertex means were 2.6 % off at worst and lost 0.23 % of the total.
  const Floor f(0.1);
  auto field = [](const Vec3 &x) -> Rgb {  // an Rgb, not an Eigen expression of a temporary
    const double r2 = (x - Vec3(0.7, 0, -0.5)).squaredNorm(), c2 = 1 / (1 + r2 / 0.64);
    return Rgb(1, 1, 1) * (2 + 100 * c2 * c2);
  };
  std::vector<Rgb> B(f.mesh.size());
  for (std::size_t i = 0; i < B.size(); ++i) B[i] = field(f.mesh[i].centroid_m);
  const std::vector<Rgb> means = patch_means(f.mesh, vertex_values(f.mesh, B));
  double worst = 0, total = 0, total_fit = 0;
  for (std::size_t i = 0; i < B.size(); ++i) {
    worst = std::max(worst, std::abs(means[i].x() / B[i].x() - 1));
    total += f.mesh[i].area_m2 * B[i].x();
    total_fit += f.mesh[i].area_m2 * means[i].x();
  }
  std::printf("  %zu patches: worst patch-mean error %.4f %%, total %.3g %%\n", B.size(), 100 * worst,
              100 * (total_fit / total - 1));
  EXPECT_LT(worst, 0.006);
  EXPECT_NEAR(total_fit / total, 1.0, 1e-9);
}

// The Cornell Box at its default mesh (max edge 0.05 m), rendered 256 × 256 three ways, at the
// reference mask's size.
struct CornellImages {
  Image flat, interpolated, gather;
};
const CornellImages &cornell_images() {
  static const CornellImages im = [] {
    const Solved s = solve_cornell(0.05);
    std::printf("  %zu patches\n", s.patches);
    CornellImages im;
    im.flat = render(*s.renderer, 256, 4, DiffuseMode::Flat);
    im.interpolated = render(*s.renderer, 256, 4, DiffuseMode::Interpolated);
    im.gather = render(*s.renderer, 256, 4, DiffuseMode::FinalGather);
    return im;
  }();
  return im;
}

// The reference mask's surface at pixel (x, y) when every mask pixel within `margin` of it is
// that surface; else −1 (near an edge).
int surface_away_from_edges(int x, int y, int margin) {
  const Image &mask = reference().mask;
  int s0 = -2;
  for (int v = y - margin; v <= y + margin; ++v)
    for (int u = x - margin; u <= x + margin; ++u) {
      if (u < 0 || v < 0 || u >= mask.width || v >= mask.height) return -1;
      const int s = int(std::lround(mask.at(u, v, 0)));
      if (s0 == -2) s0 = s;
      if (s != s0 || s < 0) return -1;
    }
  return s0;
}

TEST(Reconstruction, CornellInterpolatedAgreesWithFinalGatherAwayFromEdges) {
  // Pixel RMS of Y against final gather, relative to final gather's mean, over the pixels
  // 8 pixels (1/32 of the image) or more from any edge of a surface other than the light.
  const CornellImages &im = cornell_images();
  int light = -1;
  for (std::size_t k = 0; k < reference().names.size(); ++k)
    if (reference().names[k] == "light") light = int(k);
  double se = 0, sum = 0, se_flat = 0;
  int n = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      const int s = surface_away_from_edges(x, y, 8);
      if (s < 0 || s == light) continue;
      auto Y = [&](const Image &i) { return luminance_y(Rgb(i.at(x, y, 0), i.at(x, y, 1), i.at(x, y, 2))); };
      const double g = Y(im.gather), d = Y(im.interpolated) - g, df = Y(im.flat) - g;
      se += d * d;
      se_flat += df * df;
      sum += g;
      ++n;
    }
  ASSERT_GT(n, 20000);
  const double rms = std::sqrt(se / n) / (sum / n), rms_flat = std::sqrt(se_flat / n) / (sum / n);
  std::printf("  %d pixels away from edges: interpolated %.3f %% RMS of final gather (flat %.3f %%)\n", n, 100 * rms,
              100 * rms_flat);
  EXPECT_LT(rms, 0.01);
}

TEST(Reconstruction, CornellSurfaceMeansAreUnbiased) {
  // Every surface's mean over its pixels, interpolated against final gather (which computes
  // the direct light per pixel): within 0.3 %. Against the patches' own values (flat), which
  // weight each patch by its pixels rather than its area, within 0.5 %.
  const CornellImages &im = cornell_images();
  const Reference &ref = reference();
  const auto flat = surface_means(im.flat), interp = surface_means(im.interpolated), gather = surface_means(im.gather);
  int checked = 0;
  for (std::size_t s = 0; s < ref.names.size(); ++s) {
    if (ref.pixels[s] < 400) continue;  // faces seen nearly edge-on
    const double eg = luminance_y(interp[s]) / luminance_y(gather[s]) - 1;
    const double ef = luminance_y(interp[s]) / luminance_y(flat[s]) - 1;
    std::printf("  %-18s interpolated %+.3f %% of final gather, %+.3f %% of flat\n", ref.names[s].c_str(), 100 * eg,
                100 * ef);
    EXPECT_LT(std::abs(eg), 0.003) << ref.names[s];
    EXPECT_LT(std::abs(ef), 0.005) << ref.names[s];
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

}  // namespace
}  // namespace lw
