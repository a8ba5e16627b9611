// A frame: tiles in parallel, stratified or adaptive supersampling of each pixel through
// Renderer::Impl's camera samples.
#include "render_impl.h"
#include "lw_parallel.h"

namespace lw {

namespace {

// Sample positions of stratified supersampling: an m × m jittered grid when spp = m², else
// n-rooks (one sample per row and per column of an spp × spp grid, rows shuffled by hash).
void stratified_positions(int spp, std::uint64_t pixel_seed, bool jitter, std::vector<double> &xs,
                          std::vector<double> &ys) {
  xs.resize(std::size_t(spp));
  ys.resize(std::size_t(spp));
  const int m = int(std::lround(std::sqrt(double(spp))));
  auto jit = [&](int s, int axis) {
    if (!jitter) return 0.5;
    Rng r(hash3(pixel_seed, kSaltJitter, std::uint64_t(2 * s + axis)));
    return r.uniform();
  };
  if (m * m == spp) {
    for (int s = 0; s < spp; ++s) {
      xs[std::size_t(s)] = ((s % m) + jit(s, 0)) / m;
      ys[std::size_t(s)] = ((s / m) + jit(s, 1)) / m;
    }
    return;
  }
  std::vector<std::pair<std::uint64_t, int>> keys(static_cast<std::size_t>(spp));
  for (int s = 0; s < spp; ++s) keys[std::size_t(s)] = {hash3(pixel_seed, kSaltRooks, std::uint64_t(s)), s};
  std::sort(keys.begin(), keys.end());
  for (int s = 0; s < spp; ++s) {
    xs[std::size_t(s)] = (s + jit(s, 0)) / spp;
    ys[std::size_t(s)] = (keys[std::size_t(s)].second + jit(s, 1)) / spp;
  }
}

double contrast(const Rgb &a, const Rgb &b, const Rgb &c, const Rgb &d) {
  const Rgb hi = a.max(b).max(c.max(d)), lo = a.min(b).min(c.min(d));
  return ((hi - lo) / (hi + lo + 1e-12)).maxCoeff();
}

}  // namespace

RenderResult Renderer::render(const View &view, const RenderSettings &s) const {
  const Impl &m = *impl_;
  const auto t_prep = std::chrono::steady_clock::now();
  if (s.diffuse == DiffuseMode::FinalGather) impl_->ensure_gather();
  if (s.illuminance && s.diffuse != DiffuseMode::FinalGather) impl_->ensure_irradiance();
  RenderResult res;
  res.mode = s.diffuse;
  res.width = s.width > 0 ? s.width : view.width;
  res.height = s.height > 0 ? s.height : view.height;
  res.spp = s.spp > 0 ? s.spp : std::max(1, view.spp);
  const int W = res.width, H = res.height;
  if (W <= 0 || H <= 0) throw std::invalid_argument("render: image size must be positive");
  res.radiance = Image(W, H, 3);
  res.radiance.channel_names = {"R", "G", "B"};
  if (s.illuminance) {
    res.illuminance = Image(W, H, 1);
    res.illuminance.channel_names = {"E_lx"};
  }
  res.stats.prepare_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_prep).count();

  const Camera cam = Camera::from_view(view, W, H);
  const int ts = std::max(1, s.tile_size);
  const int tx = (W + ts - 1) / ts, ty = (H + ts - 1) / ts;
  std::atomic<std::uint64_t> samples{0}, secondary{0}, shadow{0};
  const std::uint64_t ff_rays0 = m.ff ? m.ff->rays_cast() : 0;
  const int depth = std::clamp(s.adaptive_depth, 0, 8);
  const std::int64_t S = std::int64_t(1) << depth;  // fine lattice: S points per pixel edge
  const std::uint64_t lattice_w = std::uint64_t(W) * std::uint64_t(S) + 1;

  const auto t0 = std::chrono::steady_clock::now();
  Progress progress("render " + view.name, std::size_t(tx) * std::size_t(ty));
  lw::par::parallel_for(tbb::blocked_range<int>(0, tx * ty, 1), [&](const tbb::blocked_range<int> &r) {
    Counters count;
    Impl::Ctx ctx{s, count};
    std::uint64_t n_samples = 0;
    std::vector<double> xs, ys;
    for (int tile = r.begin(); tile != r.end(); ++tile) {
      const int x0 = (tile % tx) * ts, y0 = (tile / tx) * ts;
      const int x1 = std::min(W, x0 + ts), y1 = std::min(H, y0 + ts);
      auto store = [&](int x, int y, const Rgb &L, double lux) {
        for (int c = 0; c < 3; ++c) res.radiance.at(x, y, c) = float(L[c]);
        if (s.illuminance) res.illuminance.at(x, y, 0) = float(lux);
      };
      if (!s.adaptive) {
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) {
            const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(W) + std::uint64_t(x);
            const std::uint64_t pseed = hash2(s.seed, pixel);
            stratified_positions(res.spp, pseed, s.jitter, xs, ys);
            Rgb sum(0, 0, 0);
            double lux = 0;
            for (int k = 0; k < res.spp; ++k) {
              const Impl::Sample smp = m.camera_sample(cam, x + xs[std::size_t(k)], y + ys[std::size_t(k)],
                                                       hash3(pseed, kSaltPath, std::uint64_t(k)), ctx);
              sum += smp.L;
              lux += smp.lux;
            }
            n_samples += std::uint64_t(res.spp);
            store(x, y, sum / double(res.spp), lux / res.spp);
          }
        continue;
      }
      // Adaptive subsampling on the fine lattice (X, Y) = S × pixel coordinates: a lattice
      // point's sample depends on the point only, so neighbours share their corners exactly.
      auto at = [&](std::int64_t X, std::int64_t Y) {
        ++n_samples;
        const std::uint64_t id = std::uint64_t(Y) * lattice_w + std::uint64_t(X);
        return m.camera_sample(cam, double(X) / double(S), double(Y) / double(S),
                               hash3(s.seed, kSaltLattice, id), ctx);
      };
      const int cw = x1 - x0 + 1, ch = y1 - y0 + 1;
      std::vector<Impl::Sample> corners(std::size_t(cw) * std::size_t(ch));
      for (int j = 0; j < ch; ++j)
        for (int i = 0; i < cw; ++i) corners[std::size_t(j * cw + i)] = at(std::int64_t(x0 + i) * S, std::int64_t(y0 + j) * S);
      // The mean over a square with corners a (top-left), b (top-right), c, d (bottom).
      std::function<Impl::Sample(std::int64_t, std::int64_t, std::int64_t, const Impl::Sample &,
                                 const Impl::Sample &, const Impl::Sample &, const Impl::Sample &)>
          square;
      square = [&](std::int64_t X, std::int64_t Y, std::int64_t size, const Impl::Sample &a, const Impl::Sample &b,
                   const Impl::Sample &c, const Impl::Sample &d) {
        Impl::Sample out;
        if (size > 1 && contrast(a.L, b.L, c.L, d.L) > s.adaptive_threshold) {
          const std::int64_t h = size / 2;
          const Impl::Sample top = at(X + h, Y), left = at(X, Y + h), mid = at(X + h, Y + h),
                             right = at(X + size, Y + h), bottom = at(X + h, Y + size);
          const Impl::Sample q[4] = {square(X, Y, h, a, top, left, mid), square(X + h, Y, h, top, b, mid, right),
                                     square(X, Y + h, h, left, mid, c, bottom),
                                     square(X + h, Y + h, h, mid, right, bottom, d)};
          for (const auto &e : q) {
            out.L += 0.25 * e.L;
            out.lux += 0.25 * e.lux;
          }
          return out;
        }
        // Smooth: the mean of the bilinear interpolant, the corners' mean.
        out.L = 0.25 * (a.L + b.L + c.L + d.L);
        out.lux = 0.25 * (a.lux + b.lux + c.lux + d.lux);
        return out;
      };
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const int i = x - x0, j = y - y0;
          const Impl::Sample px = square(std::int64_t(x) * S, std::int64_t(y) * S, S, corners[std::size_t(j * cw + i)],
                                         corners[std::size_t(j * cw + i + 1)], corners[std::size_t((j + 1) * cw + i)],
                                         corners[std::size_t((j + 1) * cw + i + 1)]);
          store(x, y, px.L, px.lux);
        }
    }
    samples += n_samples;
    secondary += count.secondary;
    shadow += count.shadow;
    progress.add(std::size_t(r.size()));
  });
  progress.finish();
  res.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.stats.samples = samples;
  res.stats.secondary_rays = secondary;
  res.stats.shadow_rays = shadow + (m.ff ? m.ff->rays_cast() - ff_rays0 : 0);
  return res;
}

}  // namespace lw
