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

class ReferencePath {
 public:
  virtual ~ReferencePath() = default;
  virtual int dim() const = 0;
  // The path is defined on [0, final_s]; Eval clamps s to it (at rest outside).
  virtual double final_s() const = 0;
  virtual void Eval(double s, PathSample* out) const = 0;
};

}  // namespace safecell::control
