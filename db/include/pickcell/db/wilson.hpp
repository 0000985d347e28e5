#pragma once
// The Wilson score interval for a binomial rate, so that an engineer can see
// whether 14.5% against 30.8% out of 54 trials each is a real difference.

namespace pickcell::db {

/// A rate with its 95% interval.
struct RateInterval {
  double rate = 0.0;
  double low = 0.0;
  double high = 0.0;
};

/// Wilson score interval at z = 1.96 for `k` events in `n` trials (n = 0 gives 0..1).
RateInterval wilson_interval(long k, long n);

}  // namespace pickcell::db
