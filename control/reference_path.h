#pragma once
// A nominal task reference sigma_d(s) with analytic first and second
// derivatives with respect to the path parameter s (nominal seconds).

#include "control/types.h"

namespace safecell::control {

struct PathSample {
  Vector sigma;    // (m) sigma_d(s)
  Vector dsigma;   // (m) d sigma_d / ds
  Vector ddsigma;  // (m) d2 sigma_d / ds2
};

// The reference that a path parameter moving at s_dot, s_ddot gives (chain
// rule): sigma = sigma_d(s), sigma' = sigma_d,s s_dot,
// sigma'' = sigma_d,ss s_dot^2 + sigma_d,s s_ddot. Both safety methods
// build their reference on the path with it.
inline void ReferenceOnPath(const PathSample& at_s, double s_dot, double s_ddot, Vector* sigma, Vector* sigma_dot,
                            Vector* sigma_ddot) {
  *sigma = at_s.sigma;
  *sigma_dot = at_s.dsigma * s_dot;
  *sigma_ddot = at_s.ddsigma * (s_dot * s_dot) + at_s.dsigma * s_ddot;
}

class ReferencePath {
 public:
  virtual ~ReferencePath() = default;
  virtual int dim() const = 0;
  // The path is defined on [0, final_s]; SampleAt computes sigma_d(s) and its
  // derivatives afresh (nothing cached), clamping s to it (at rest outside).
  virtual double final_s() const = 0;
  virtual void SampleAt(double s, PathSample* out) const = 0;
};

}  // namespace safecell::control
