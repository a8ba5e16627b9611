// The Cornell Box's reference from an independent renderer, Mitsuba 3's path tracer (the data
// and the script that made it are in tests/reference/): that it is what it claims to be.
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

// The per-surface means at three patch sizes (dense and hierarchical), the 64 × 64 images with
// and without final gather, the convergence and the floor's colour bleeding are rows and
// checks of the validation report (tests/validation/validate.cpp, docs/validation.md), which
// ctest recomputes: they are not solved a second time here.

}  // namespace
}  // namespace lw
