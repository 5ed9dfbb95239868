#include "core/stats.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace lcagent {

double RegularizedGammaP(double a, double x) {
  if (x <= 0) return 0.0;
  const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1) {
    // Series expansion.
    double sum = 1.0 / a, term = sum;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return sum * std::exp(log_prefix);
  }
  // Continued fraction for Q (modified Lentz).
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-15) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

double ChiSquareQuantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) throw Error("ChiSquareQuantile: need 0 < p < 1 and dof > 0");
  double lo = 0, hi = std::max(1.0, dof);
  while (RegularizedGammaP(dof / 2, hi / 2) < p) hi *= 2;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (RegularizedGammaP(dof / 2, mid / 2) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Interval PoissonRateInterval(int64_t events, double exposure, double confidence) {
  if (exposure <= 0) throw Error("PoissonRateInterval: exposure must be positive");
  const double alpha = 1 - confidence;
  Interval r;
  if (events == 0) {
    r.low = 0;
    r.high = ChiSquareQuantile(confidence, 2.0) / 2 / exposure;  // one-sided: -ln(alpha) / exposure
    return r;
  }
  r.low = ChiSquareQuantile(alpha / 2, 2.0 * events) / 2 / exposure;
  r.high = ChiSquareQuantile(1 - alpha / 2, 2.0 * events + 2) / 2 / exposure;
  return r;
}

MeanStd ComputeMeanStd(const std::vector<double>& xs) {
  MeanStd m;
  if (xs.empty()) return m;
  for (double x : xs) m.mean += x;
  m.mean /= xs.size();
  if (xs.size() > 1) {
    double ss = 0;
    for (double x : xs) ss += (x - m.mean) * (x - m.mean);
    m.std = std::sqrt(ss / (xs.size() - 1));
  }
  return m;
}

Spread ComputeSpread(std::vector<double> xs) {
  if (xs.empty()) return {};
  std::sort(xs.begin(), xs.end());
  return {xs.front(), xs[xs.size() / 2], xs.back()};
}

}  // namespace lcagent
