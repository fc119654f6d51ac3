#include "sleipnir/perception/receptive_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "sleipnir/core/check.hpp"

namespace sleipnir::perception {

double receptive_field_window(double r_px, double radius_px) {
  if (r_px >= radius_px) return 0.0;
  const double q = 1.0 - (r_px * r_px) / (radius_px * radius_px);
  return q * q;
}

// ---------------------------------------------------------------------------------------------
PhaseOffsetTable::PhaseOffsetTable(const std::vector<double>& odd_profile, const std::vector<double>& even_profile,
                                   double step_px)
    : odd_profile_(odd_profile), even_profile_(even_profile), half_(int(odd_profile.size()) / 2) {
  // Sample the phase from the centre outwards while it keeps increasing and the odd response
  // keeps a usable share of its peak; that is the range the table may invert.
  double o0 = 0.0, e0 = 0.0;
  unit_response(0.0, o0, e0);
  std::vector<double> pos_s, pos_phase, pos_mag;
  double last = -10.0;
  for (double s = 0.0; s <= half_ + 0.5; s += step_px) {
    double o = 0.0, e = 0.0;
    unit_response(s, o, e);
    if (o <= 0.02 * o0) break;
    const double ph = std::atan2(e, o);
    if (ph <= last) break;
    last = ph;
    pos_s.push_back(s);
    pos_phase.push_back(ph);
    pos_mag.push_back(std::hypot(o, e));
  }
  trusted_px_ = pos_s.empty() ? 0.0 : pos_s.back();
  // The law is odd in the offset: phase(-s) = -phase(s), magnitude even.
  const std::size_t n = pos_s.size();
  for (std::size_t k = n; k-- > 1;) {
    offset_.push_back(float(-pos_s[k]));
    phase_.push_back(float(-pos_phase[k]));
    magnitude_.push_back(float(pos_mag[k]));
  }
  for (std::size_t k = 0; k < n; ++k) {
    offset_.push_back(float(pos_s[k]));
    phase_.push_back(float(pos_phase[k]));
    magnitude_.push_back(float(pos_mag[k]));
  }
  if (phase_.size() >= 2) {
    const std::size_t buckets = 2 * phase_.size();
    bucket_scale_ = float(double(buckets) / (double(phase_.back()) - double(phase_.front())));
    bucket_first_.resize(buckets + 1);
    for (std::size_t b = 0; b <= buckets; ++b) {
      const float lo = phase_.front() + float(b) / bucket_scale_;
      bucket_first_[b] = int(std::upper_bound(phase_.begin(), phase_.end(), lo) - phase_.begin());
    }
  }
}

void PhaseOffsetTable::unit_response(double offset_px, double& odd, double& even) const {
  // A unit dark-to-light step at x = offset: pixel column i (covering [i - 0.5, i + 0.5]) is
  // bright over the part right of the edge.
  odd = 0.0;
  even = 0.0;
  for (int i = -half_; i <= half_; ++i) {
    const double cover = std::clamp(i + 0.5 - offset_px, 0.0, 1.0);
    odd += cover * odd_profile_[std::size_t(i + half_)];
    even += cover * even_profile_[std::size_t(i + half_)];
  }
}

double PhaseOffsetTable::min_unit_magnitude(double max_offset_px) const {
  double m = 1e30;
  for (std::size_t k = 0; k < offset_.size(); ++k)
    if (std::fabs(offset_[k]) <= max_offset_px) m = std::min(m, double(magnitude_[k]));
  return m < 1e30 ? m : 0.0;
}

EdgeEstimate PhaseOffsetTable::estimate(float odd, float even) const {
  EdgeEstimate e;
  if (phase_.size() < 2 || (odd == 0.0f && even == 0.0f)) return e;
  const float sign = odd >= 0.0f ? 1.0f : -1.0f;
  const float phase = std::atan2(sign * even, std::fabs(odd));
  if (phase < phase_.front() || phase > phase_.back()) return e;
  // The first sample above the phase (std::upper_bound's answer): from its bucket's start, a step
  // back where the bucket's rounding overshot, then forward.
  const int last_bucket = int(bucket_first_.size()) - 1;
  int i = bucket_first_[std::size_t(std::clamp(int((phase - phase_.front()) * bucket_scale_), 0, last_bucket))];
  while (i > 0 && phase_[std::size_t(i - 1)] > phase) --i;
  while (i < int(phase_.size()) && phase_[std::size_t(i)] <= phase) ++i;
  const std::size_t hi = std::min<std::size_t>(std::size_t(i), phase_.size() - 1);
  const std::size_t lo = hi - 1;
  const float t = (phase - phase_[lo]) / (phase_[hi] - phase_[lo]);
  e.offset_px = offset_[lo] + t * (offset_[hi] - offset_[lo]);
  const float unit = magnitude_[lo] + t * (magnitude_[hi] - magnitude_[lo]);
  e.contrast = sign * std::hypot(odd, even) / unit;
  e.valid = true;
  return e;
}

// ---------------------------------------------------------------------------------------------
ReceptiveFieldBank::ReceptiveFieldBank(int diameter_px) : diameter_px_(diameter_px) {
  // The parameter tables refuse other diameters at the boundary (sparse_features.hpp).
  SLEIPNIR_CHECK(diameter_px >= 5 && diameter_px <= 101) << "receptive field diameter " << diameter_px << " px";
  const double radius = 0.5 * diameter_px;
  reach_ = int(std::ceil(radius)) - 1;
  side_ = 2 * reach_ + 1;
  // Zero-mean second-order filters: subtract the window-weighted mean of x^2.
  double sw = 0.0, sx2w = 0.0;
  for (int j = -reach_; j <= reach_; ++j) {
    for (int i = -reach_; i <= reach_; ++i) {
      const double w = receptive_field_window(std::hypot(i, j), radius);
      sw += w;
      sx2w += double(i) * i * w;
    }
  }
  const double mean_x2 = sx2w / sw;
  // Scale: unit odd response to a unit step through the centre, and the even filter alike.
  taps_.assign(std::size_t(side_ * side_ * 4), 0.0f);
  row_begin_.assign(std::size_t(side_), 0);
  row_end_.assign(std::size_t(side_), 0);
  std::vector<double> odd_profile(std::size_t(side_), 0.0), even_profile(std::size_t(side_), 0.0);
  double odd_half = 0.0, even_abs = 0.0;
  for (int j = -reach_; j <= reach_; ++j) {
    for (int i = -reach_; i <= reach_; ++i) {
      const double w = receptive_field_window(std::hypot(i, j), radius);
      if (i > 0) odd_half += i * w;
      even_abs += std::fabs((double(i) * i - mean_x2) * w);
    }
  }
  const double odd_scale = 1.0 / odd_half, even_scale = 2.0 / even_abs;
  for (int j = -reach_; j <= reach_; ++j) {
    int first = side_, last = -1;
    for (int i = -reach_; i <= reach_; ++i) {
      const double w = receptive_field_window(std::hypot(i, j), radius);
      if (w <= 0.0) continue;
      first = std::min(first, i + reach_);
      last = std::max(last, i + reach_);
      const double odd_n = i * w * odd_scale, even_n = (double(i) * i - mean_x2) * w * even_scale;
      const double odd_a = j * w * odd_scale, even_a = (double(j) * j - mean_x2) * w * even_scale;
      float* t = &taps_[std::size_t(((j + reach_) * side_ + (i + reach_)) * 4)];
      t[0] = float(odd_n);
      t[1] = float(even_n);
      t[2] = float(odd_a);
      t[3] = float(even_a);
      odd_profile[std::size_t(i + reach_)] += double(t[0]);
      even_profile[std::size_t(i + reach_)] += double(t[1]);
    }
    row_begin_[std::size_t(j + reach_)] = last < 0 ? 0 : first;
    row_end_[std::size_t(j + reach_)] = last < 0 ? 0 : last + 1;
  }
  table_ = PhaseOffsetTable(odd_profile, even_profile, 1.0 / 64.0);
}

FilterResponse ReceptiveFieldBank::respond(const cv::Mat& image, int cx, int cy) const {
  typedef float v4 __attribute__((vector_size(16)));
  // Two accumulators so that consecutive taps do not wait on each other's additions.
  v4 acc0 = {0.0f, 0.0f, 0.0f, 0.0f}, acc1 = acc0;
  for (int j = 0; j < side_; ++j) {
    const float* row = image.ptr<float>(cy - reach_ + j) + (cx - reach_);
    const float* t = taps_.data() + std::size_t(j * side_) * 4;
    const int end = row_end_[std::size_t(j)];
    int i = row_begin_[std::size_t(j)];
    for (; i + 1 < end; i += 2) {
      v4 t0, t1;
      std::memcpy(&t0, t + 4 * i, sizeof t0);
      std::memcpy(&t1, t + 4 * i + 4, sizeof t1);
      acc0 += row[i] * t0;
      acc1 += row[i + 1] * t1;
    }
    if (i < end) {
      v4 t0;
      std::memcpy(&t0, t + 4 * i, sizeof t0);
      acc0 += row[i] * t0;
    }
  }
  const v4 acc = acc0 + acc1;
  return {acc[0], acc[1], acc[2], acc[3]};
}

cv::Mat ReceptiveFieldBank::kernel(int which) const {
  cv::Mat k(side_, side_, CV_32FC1);
  for (int j = 0; j < side_; ++j) {
    for (int i = 0; i < side_; ++i) k.at<float>(j, i) = taps_[std::size_t((j * side_ + i) * 4 + which)];
  }
  return k;
}

}  // namespace sleipnir::perception
