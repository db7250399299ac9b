#pragma once
/// \file hand_draft.hpp
/// A working hand.yaml drafted from a robot description alone (`eigengrasp hand new`, docs/ADD_A_HAND.md):
/// the palm, the approach, the closing direction, two default eigengrasps and virtual contacts, each
/// guessed from the tree and its geometry and each overridable.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/core/transform.hpp"

namespace eigengrasp {

struct HandDraftOptions {
  std::string name;              ///< the hand's name (default: the description file's stem)
  std::string palm;              ///< the palm link (default: the deepest link every fingertip hangs from)
  std::optional<Vec3> approach;  ///< the approach direction in the palm frame (default: the palm's inner normal)
  double tip_friction = 1.0;     ///< μ of the distal links' virtual contacts (GraspIt!'s rubber tips)
  double link_friction = 0.5;    ///< μ of the other virtual contacts
  /// A parallel jaw (two fingers, one posture joint) gets soft pads with this γ (m); 0: point contacts.
  double jaw_torsion = 0.005;
};

/// One finger as the draft saw it.
struct DraftFinger {
  std::string distal, middle;       ///< links carrying virtual contacts (middle empty for a one-link finger)
  std::vector<std::string> joints;  ///< its posture joints, palm to tip
  /// Read as an opposing thumb: its joints moved the tip across the palm at rest, and were read again
  /// swung into opposition (docs/ADD_A_HAND.md).
  bool opposing = false;
};

struct HandDraft {
  std::string yaml;  ///< the hand.yaml text
  std::string name, palm;
  Vec3 approach{Vec3::UnitZ()};  ///< palm frame
  Vec3 approach_origin{Vec3::Zero()};
  std::vector<DraftFinger> fingers;
  std::vector<std::string> posture_joints;
  std::vector<std::string> flexion, spread;  ///< how each posture joint was read
  int contacts = 0;
  bool parallel_jaw = false;
  std::vector<std::string> notes;  ///< what was guessed, for the user to check
};

/// Drafts a hand.yaml for a URDF or MJCF description, to be written into `out_dir` (its `description:`
/// is the description's path relative to it). The guesses:
/// - palm: the deepest link that every fingertip (a leaf with collision geometry below a movable joint)
///   descends from; joints above it (a wrist, an arm) stay out of the posture;
/// - approach: the palm's inner normal, the side the fingers flex towards (their distal joints' mean axis
///   crossed with the palm-to-fingertips direction, signed by the larger flexion range), from the palm
///   surface on that side;
/// - closing: each posture joint's sign that moves its fingertip towards a grasp centre in front of the
///   palm (flexion); joints that move it mostly sideways close by 0 (spread);
/// - eigengrasps: "close", every flexion joint from open (−0.2) to its closing limit (0.8), and "spread",
///   the spread joints moving the fingertips apart;
/// - virtual contacts: on each finger's distal and middle links, where their collision surface faces the
///   grasp centre at the half-closed posture, and one on the palm.
/// Throws Error naming the file for a description it cannot read or a hand it cannot find fingers in.
HandDraft draftHand(const std::filesystem::path& description, const std::filesystem::path& out_dir,
                    const HandDraftOptions& options = {});

}  // namespace eigengrasp
