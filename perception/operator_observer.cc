#include "perception/operator_observer.h"

namespace safecell::perception {

control::OperatorEstimate IdealObserver::Observe(double t, const twin::OperatorState& truth) {
  control::OperatorEstimate e;
  e.t_capture = t;
  e.p_WO = truth.p_WC;
  e.v_WO = truth.v_WC;
  e.a_WO = truth.a_WC;
  return e;
}

}  // namespace safecell::perception
