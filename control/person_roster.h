#pragma once
// The persons a safety governor acts on this tick: each valid estimate, and
// for a person who is lost (no valid estimate now) her last valid one,
// which then ages. A person never seen is not on the roster. Shared by the
// protective layer and the shield.

#include <vector>

#include "control/operator_estimate.h"

namespace safecell::control {

class PersonRoster {
 public:
  // Returns whether any person is lost this tick. Allocates nothing once
  // its vectors have grown.
  bool Update(const std::vector<OperatorEstimate>& persons) {
    if (last_valid_.size() != persons.size()) last_valid_.assign(persons.size(), OperatorEstimate{});
    known_.clear();
    index_.clear();
    bool lost = false;
    for (size_t k = 0; k < persons.size(); ++k) {
      if (persons[k].valid) {
        last_valid_[k] = persons[k];
      } else {
        lost = true;
        if (!last_valid_[k].valid) continue;
      }
      known_.push_back(last_valid_[k]);
      index_.push_back(static_cast<int>(k));
    }
    return lost;
  }
  const std::vector<OperatorEstimate>& known() const { return known_; }
  // known()[k] is the caller's person index()[k].
  const std::vector<int>& index() const { return index_; }

 private:
  std::vector<OperatorEstimate> last_valid_, known_;
  std::vector<int> index_;
};

}  // namespace safecell::control
