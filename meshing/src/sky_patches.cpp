// Tregenza's and Reinhart's sky subdivisions (sky.h).
#include "lightwell/sky.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lw {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr int kRows = 7;
constexpr int kTregenzaRow[kRows] = {30, 30, 24, 24, 18, 12, 6};  // patches per 12° row, from the horizon up
}  // namespace

SkyPatches::SkyPatches(int m) : m_(m) {
  if (m < 1 || m > 12) throw std::invalid_argument("sky subdivision MF:" + std::to_string(m) + " is not 1…12");
  row_deg_ = 90.0 / (kRows * m + 0.5);
  // The ground.
  alt_.push_back(-90);
  az_.push_back(0);
  omega_.push_back(2 * kPi);
  for (int i = 0; i < kRows * m; ++i) {
    const int n = kTregenzaRow[i / m] * m;
    row_first_.push_back(int(alt_.size()));
    row_count_.push_back(n);
    const double lo = i * row_deg_ * kDeg, hi = (i + 1) * row_deg_ * kDeg;
    for (int j = 0; j < n; ++j) {
      alt_.push_back((i + 0.5) * row_deg_);
      az_.push_back(360.0 * j / n);
      omega_.push_back(2 * kPi * (std::sin(hi) - std::sin(lo)) / n);
    }
  }
  // The zenith cap.
  row_first_.push_back(int(alt_.size()));
  row_count_.push_back(1);
  alt_.push_back(90);
  az_.push_back(0);
  omega_.push_back(2 * kPi * (1 - std::sin(kRows * m * row_deg_ * kDeg)));
}

int SkyPatches::patch(double altitude_deg, double azimuth_deg) const {
  if (!(altitude_deg > 0)) return 0;
  const int row = std::min(int(altitude_deg / row_deg_), int(row_count_.size()) - 1);
  const int n = row_count_[std::size_t(row)];
  if (n == 1) return row_first_[std::size_t(row)];
  double a = std::fmod(azimuth_deg, 360.0);
  if (a < 0) a += 360;
  const int j = int(std::floor(a * n / 360.0 + 0.5)) % n;
  return row_first_[std::size_t(row)] + j;
}

void SkyPatches::bounds(int p, double *lo, double *hi, double *half) const {
  if (p == 0) {
    *lo = -90, *hi = 0, *half = 180;
    return;
  }
  const int rows = int(row_count_.size());
  const int row = int(std::upper_bound(row_first_.begin(), row_first_.end(), p) - row_first_.begin()) - 1;
  *lo = row * row_deg_;
  *hi = row == rows - 1 ? 90.0 : (row + 1) * row_deg_;
  *half = 180.0 / row_count_[std::size_t(row)];
}

PatchMeans::PatchMeans(const SkyPatches &patches, const SkyDistribution &frame, int k, int k_horizon) {
  begin_.push_back(0);
  for (int p = 1; p < patches.size(); ++p) {
    double lo, hi, half;
    patches.bounds(p, &lo, &hi, &half);
    const int n = std::max(1, lo < 6 ? std::max(k, k_horizon) : k);
    const double s0 = std::sin(lo * kDeg), s1 = std::sin(hi * kDeg), sc = (s0 + s1) / 2;
    double ss = 0, pp = 0;
    for (int i = 0; i < n; ++i) {
      const double sa = s0 + (i + 0.5) * (s1 - s0) / n, alt = std::asin(sa) / kDeg;
      for (int j = 0; j < n; ++j) {
        const double dphi = (-half + (j + 0.5) * 2 * half / n) * kDeg;
        dirs_.push_back(frame.direction(alt, patches.azimuth_deg(p) + dphi / kDeg));
        ds_.push_back(sa - sc);
        dphi_.push_back(half < 180 ? dphi : 0.0);
        ss += (sa - sc) * (sa - sc), pp += dphi_.back() * dphi_.back();
      }
    }
    begin_.push_back(dirs_.size());
    ss_.push_back(ss);
    pp_.push_back(pp);
  }
}

std::vector<double> PatchMeans::operator()(const SkyDistribution &sky, std::vector<double> *gradient) const {
  std::vector<double> out(begin_.size(), 0.0);
  if (gradient) gradient->assign(2 * begin_.size(), 0.0);
  out[0] = sky.ground_luminance_cd_m2();
  for (std::size_t p = 1; p < begin_.size(); ++p) {
    double sum = 0, gs = 0, gp = 0;
    for (std::size_t s = begin_[p - 1]; s < begin_[p]; ++s) {
      const double l = sky.luminance_cd_m2(dirs_[s]);
      sum += l, gs += l * ds_[s], gp += l * dphi_[s];
    }
    out[p] = sum / double(begin_[p] - begin_[p - 1]);
    if (gradient) {
      (*gradient)[2 * p] = ss_[p - 1] > 0 ? gs / ss_[p - 1] : 0.0;
      (*gradient)[2 * p + 1] = pp_[p - 1] > 0 ? gp / pp_[p - 1] : 0.0;
    }
  }
  return out;
}

std::vector<double> patch_mean_luminance_cd_m2(const SkyDistribution &sky, const SkyPatches &patches, int k) {
  return PatchMeans(patches, sky, k, k)(sky);
}

}  // namespace lw
