// MakeClearanceQuery (twin/clearance_query.h): the backends by name. The
// one place that knows both, in the target safecell_clearance with the
// whole-cell query; each backend is a target of its own
// (safecell_clearance_fcl: FCL and libccd; safecell_clearance_bullet:
// Bullet's GJK/EPA), so a client of the interface links neither.
#include <stdexcept>
#include <string>

#include "twin/clearance_query.h"
#include "twin/clearance_query_base.h"

namespace safecell::twin {

std::unique_ptr<ClearanceQuery> MakeClearanceQuery(ClearanceBackend backend) {
  switch (backend) {
    case ClearanceBackend::kFcl:
      return internal::MakeFclClearanceQuery();
    case ClearanceBackend::kBullet:
      return internal::MakeBulletClearanceQuery();
  }
  throw std::invalid_argument("MakeClearanceQuery: unknown backend " + std::to_string(static_cast<int>(backend)) +
                              " (expected ClearanceBackend::kFcl or kBullet)");
}

}  // namespace safecell::twin
