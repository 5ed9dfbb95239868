// Small statistics helpers for the measurements lcagent reports.
#pragma once

#include <cstdint>
#include <vector>

namespace lcagent {

// A two-sided confidence interval [low, high].
struct Interval {
  double low = 0;
  double high = 0;
};

// Regularised lower incomplete gamma P(a, x).
double RegularizedGammaP(double a, double x);

// Quantile of the chi-square distribution with `dof` degrees of freedom (dof > 0, 0 < p < 1).
double ChiSquareQuantile(double p, double dof);

// Exact (Garwood) confidence interval for a Poisson rate: `events` seen over `exposure` units.
// With zero events the low end is 0 and the high end is the one-sided bound.
Interval PoissonRateInterval(int64_t events, double exposure, double confidence = 0.95);

// Mean and sample standard deviation.
struct MeanStd {
  double mean = 0;
  double std = 0;
};
MeanStd ComputeMeanStd(const std::vector<double>& xs);

// The smallest, middle and largest of repeated measurements (the median of an even count is the
// upper middle one, a value that was measured); all 0 for none.
struct Spread {
  double min = 0;
  double median = 0;
  double max = 0;
};
Spread ComputeSpread(std::vector<double> xs);

}  // namespace lcagent
