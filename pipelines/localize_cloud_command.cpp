// eigengrasp localize --cloud: tabletop segmentation, registration of known models, hulls of the rest.
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"

namespace eigengrasp::cli {

int localizeCloudCommand(const LocalizeArgs&) {
  throw Error(ErrorCode::InvalidArgument, "localize", "--cloud is not built yet: point-cloud localization is the open part of this issue");
}

}  // namespace eigengrasp::cli
