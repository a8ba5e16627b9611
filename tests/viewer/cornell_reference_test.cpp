// The Cornell Box against an independent renderer: Mitsuba 3's path tracer (the data and
// the script that made it are in tests/reference/). lightwell solves the box, renders it
// from the published camera without final gather, and compares per surface, as an image,
// and in its colour bleeding.
#include "cornell_reference.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace lw {
namespace {

using namespace lwtest;

TEST(CornellReference, ReferenceLightMatchesTheSceneEmitter) {
  // The pitfall the reference guards against: Mitsuba's area-light radiance is lightwell's
  // exitance / π. The light's measured radiance is its emission plus a little reflection.
  const Reference &ref = reference();
  const Scene scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
  const Rgb emitted = scene.materials[scene.find_material("light")].emission_lm_m2 / M_PI;
  for (std::size_t s = 0; s < ref.names.size(); ++s) {
    if (ref.names[s] != "light") continue;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ref.mean[s][c] / emitted[c], 1.0, 0.01) << c;
  }
}

TEST(CornellReference, ReferenceNoiseIsWellUnderOnePercent) {
  // The reference's Monte Carlo noise on every compared surface's mean luminance (per
  // channel, estimated by its script from adjacent-pixel differences; summed with the Y
  // weights, an upper bound whatever the channels' correlation) must be small beside the
  // 3 % and 5 % tolerances.
  std::ifstream in(kRef + "/reference.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  int checked = 0;
  for (const auto &s : j["surfaces"]) {
    if (s["pixels"].get<int>() < 100) continue;
    ASSERT_TRUE(s.contains("mc_noise_cd_m2")) << s["name"];
    const auto &n = s["mc_noise_cd_m2"];
    const double noise_y = 0.2126 * n[0].get<double>() + 0.7152 * n[1].get<double>() + 0.0722 * n[2].get<double>();
    EXPECT_LT(noise_y / s["mean_luminance_cd_m2"].get<double>(), 0.005) << s["name"];
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(CornellReference, PerSurfaceRadianceAndConvergence) {
  const double sizes[] = {0.08, 0.05, 0.035};
  std::vector<SurfaceErrors> errs;
  for (double h : sizes) {
    const Solved s = solve_cornell(h, SolveMethod::GaussSeidel);
    errs.push_back(compare_surfaces(render(*s.renderer, reference().mask.width, 4, DiffuseMode::Interpolated),
                                    true, s.patches));
    std::printf("  max edge %.3f m: worst large surface %.2f%%, worst block face %.2f%%, mean %.2f%%\n", h,
                100 * errs.back().large, 100 * errs.back().blocks, 100 * errs.back().mean_abs);
  }
  // The finest mesh: within 3 % on every large surface, 5 % on the block faces.
  EXPECT_LT(errs.back().large, 0.03);
  EXPECT_LT(errs.back().blocks, 0.05);
  // Convergence: the mean error does not grow as the patches shrink.
  for (std::size_t k = 1; k < errs.size(); ++k) EXPECT_LE(errs[k].mean_abs, errs[k - 1].mean_abs + 1e-3) << k;
}

// The hierarchical solve of the finest mesh, to the same tolerances as the dense one.
TEST(CornellReference, HierarchicalPerSurfaceRadiance) {
  const Solved s = solve_cornell(0.035, SolveMethod::Hierarchical);
  const SurfaceErrors e = compare_surfaces(render(*s.renderer, reference().mask.width, 4, DiffuseMode::Interpolated),
                                           true, s.patches);
  std::printf("  hierarchical: worst large surface %.2f%%, worst block face %.2f%%, mean %.2f%%\n", 100 * e.large,
              100 * e.blocks, 100 * e.mean_abs);
  EXPECT_LT(e.large, 0.03);
  EXPECT_LT(e.blocks, 0.05);
}

TEST(CornellReference, ImageAndColourBleeding) {
  const Reference &ref = reference();
  const Solved s = solve_cornell(0.035);
  const Image interp = render(*s.renderer, 64, 16, DiffuseMode::Interpolated);
  const Image gather = render(*s.renderer, 64, 16, DiffuseMode::FinalGather);
  const double rms_interp = relative_rms(interp, ref.radiance64), rms_gather = relative_rms(gather, ref.radiance64);
  std::printf("  64 x 64 relative RMS: interpolated %.3f, final gather %.3f\n", rms_interp, rms_gather);
  // Measured: 2.5 % interpolated, 1.6 % with final gather (7,619 patches). The threshold of
  // 5 % holds the per-surface errors (≤ 1.2 %), the reference's own per-pixel noise (about
  // 1 % at 4,096 samples), and the shadow edges that vertex interpolation blurs by design;
  // final gather recomputes direct light per pixel, so its difference must be smaller.
  EXPECT_LT(rms_interp, 0.05);
  EXPECT_LT(rms_gather, rms_interp);

  // Colour bleeding: the floor near the red wall (image left) is redder than near the
  // green wall (right). Compare the ratio of the two sides' R/G with the reference's.
  const Image big = render(*s.renderer, ref.mask.width, 4, DiffuseMode::Interpolated);
  int floor_id = -1;
  for (std::size_t k = 0; k < ref.names.size(); ++k)
    if (ref.names[k] == "floor") floor_id = int(k);
  auto side_rg = [&](const Image &img, bool left) {
    double r = 0, g = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        if (int(std::lround(ref.mask.at(x, y, 0))) != floor_id) continue;
        if (left ? x >= img.width / 3 : x < 2 * img.width / 3) continue;
        r += img.at(x, y, 0);
        g += img.at(x, y, 1);
      }
    return r / g;
  };
  // The reference's full-resolution image is not stored, only its means; its side ratios
  // come from the 64 × 64 image with the mask downsampled by taking every 4th pixel.
  Image mask64(64, 64, 1);
  const int step = ref.mask.width / 64;
  auto side_rg64 = [&](const Image &img, bool left) {
    double r = 0, g = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        if (int(std::lround(ref.mask.at(x * step + step / 2, y * step + step / 2, 0))) != floor_id) continue;
        if (left ? x >= 64 / 3 : x < 2 * 64 / 3) continue;
        r += img.at(x, y, 0);
        g += img.at(x, y, 1);
      }
    return r / g;
  };
  const double lw_ratio = side_rg(big, true) / side_rg(big, false);
  const double lw64_ratio = side_rg64(interp, true) / side_rg64(interp, false);
  const double ref_ratio = side_rg64(ref.radiance64, true) / side_rg64(ref.radiance64, false);
  std::printf("  floor R/G, left third over right third: lightwell %.3f (64 x 64: %.3f), reference %.3f\n", lw_ratio,
              lw64_ratio, ref_ratio);
  EXPECT_GT(lw_ratio, 1.0);
  EXPECT_NEAR(lw64_ratio / ref_ratio, 1.0, 0.05);
}

}  // namespace
}  // namespace lw
