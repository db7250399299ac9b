#pragma once
/// \file hand_new.hpp
/// `eigengrasp hand new` as a library: draft a hand.yaml from a URDF or MJCF (hand/hand_draft.hpp), write
/// it with a render, load it back and check that it plans form-closure grasps (docs/ADD_A_HAND.md).
#include <filesystem>
#include <string>
#include <vector>

#include "eigengrasp/hand/hand_draft.hpp"

namespace eigengrasp {

/// One object of the planning check.
struct HandCheckResult {
  std::string object;
  bool found = false;
  double seconds = 0.0;   ///< to the first form-closure grasp (or the whole run)
  double epsilon = 0.0;
  long steps = 0;
  std::string reason;     ///< the planner's
};

struct NewHandOptions {
  HandDraftOptions draft;
  /// Objects the check plans on (names under datasets/objects or mesh paths); empty: no check.
  std::vector<std::string> check_objects{"mug", "soup_can"};
  long check_steps = 40000;  ///< annealing steps per object (a step limit: the same answer on any machine)
  bool render = true;        ///< DIR/hand.png, the eigengrasp origin, four views
};

struct NewHandReport {
  HandDraft draft;
  std::filesystem::path yaml, picture;
  std::vector<HandCheckResult> checks;
  bool plans() const;  ///< every checked object got a form-closure grasp (true with no check)
};

/// Drafts, writes `out_dir/hand.yaml` (and `hand.png`), loads the file back (the draft must be a valid
/// hand) and runs the check. Throws Error for an unreadable description or a draft that does not load.
NewHandReport newHand(const std::filesystem::path& description, const std::filesystem::path& out_dir, const NewHandOptions& options = {});

/// The report as JSON (`eigengrasp.hand_new/1`, docs/FORMATS.md), newline-terminated.
std::string newHandJson(const NewHandReport& report);

}  // namespace eigengrasp
