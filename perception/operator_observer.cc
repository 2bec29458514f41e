#include "perception/operator_observer.h"

namespace safecell::perception {

void IdealObserver::Observe(double t, const std::vector<twin::OperatorState>& truths,
                            std::vector<control::OperatorEstimate>* estimates) {
  estimates->resize(truths.size());
  for (size_t p = 0; p < truths.size(); ++p) {
    control::OperatorEstimate& e = (*estimates)[p];
    e = control::OperatorEstimate{};
    e.t_capture = t;
    e.p_WO = truths[p].p_WC;
    e.v_WO = truths[p].v_WC;
    e.a_WO = truths[p].a_WC;
  }
}

}  // namespace safecell::perception
