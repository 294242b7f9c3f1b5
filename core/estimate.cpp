#include "core/estimate.h"

namespace rassl {

std::string_view ToString(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::kConverged:
      return "converged";
    case EstimateStatus::kTracking:
      return "tracking";
    case EstimateStatus::kNoSignal:
      return "no_signal";
    case EstimateStatus::kDiverged:
      return "diverged";
  }
  return "diverged";
}

}  // namespace rassl
