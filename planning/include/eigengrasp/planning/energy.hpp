#pragma once
/// \file energy.hpp
/// The search energies of GraspIt!'s eigengrasp planner (graspit.md §3), on Embree distance queries.
/// Distances inside the energies are in millimetres, as in GraspIt!, so its annealing parameters keep
/// their meaning; everything outside is SI.
#include <string>

#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/hand/hand_state.hpp"

namespace eigengrasp {

enum class EnergyType {
  Contact,                 ///< (1/N) Σ |pᵢ| + 50·(1 − ĉᵢ·p̂ᵢ): virtual contacts onto the surface (§3.2)
  PotentialQuality,        ///< −ε of the force-only hull of distance-weighted contacts; +1 if none (§3.3);
                           ///< a hand with soft contacts: closed in the 6-D wrench space (LP), from two contacts on
  GuidedPotentialQuality,  ///< contact energy until the potential quality closes, then −ε (§3.4)
};
const char* toString(EnergyType type);
EnergyType energyTypeFromString(const std::string& name);  ///< "contact", "potential_quality", "guided"

struct EnergyResult {
  bool legal = false;  ///< the hand does not penetrate the object
  double energy = 0.0;
};

/// Per-chain scratch of GraspEnergy (the model/data split): each virtual contact's closest object point at
/// the last evaluation. The distance to it bounds the new distance from above, so the next query searches
/// a ball of that radius instead of the whole band: the same exact answer, found sooner when the hand
/// moved little (late in a chain). One per thread; never shared.
struct GraspEnergyData {
  static constexpr std::size_t kMaxContacts = 64;
  Vec3 last_point[kMaxContacts];
  bool valid[kMaxContacts] = {};
};

/// Evaluates states of one hand against one object. Immutable and thread-safe: each thread passes its
/// own HandState.
class GraspEnergy {
public:
  /// \param object_body the object's body in `scene` (its pose is the object frame)
  /// \param object_center, object_max_radius the object's centre of mass and max radius (object frame)
  /// \param friction when > 0, every virtual contact's μ in the potential-quality energies (else the hand
  ///        file's): PlannerOptions::closure_friction, so the search seeks what the closure test keeps
  GraspEnergy(const HandModel& hand, const Scene& scene, int object_body, const Vec3& object_center,
              double object_max_radius, EnergyType type, double friction = 0.0);

  EnergyResult evaluate(const HandState& state) const;
  /// The search energy alone (no legality test). `data`, if given, speeds up the distance queries of a
  /// chain of nearby states (see GraspEnergyData); the result is the same with or without it.
  double energy(const HandState& state, GraspEnergyData* data = nullptr) const;
  double contactEnergy(const HandState& state) const;
  double potentialQualityEnergy(const HandState& state) const;
  /// No link's surface samples lie inside the object (bounding spheres first; a fast, sample-based test,
  /// made exact later by auto-grasp's start check).
  bool legal(const HandState& state) const;
  EnergyType type() const { return type_; }

private:
  struct ContactDistance {
    double distance_mm;
    Vec3 direction;  ///< unit, from the virtual contact towards the object
  };
  ContactDistance toObject(const Vec3& p_world, Vec3* hint = nullptr, bool* hint_valid = nullptr) const;
  std::size_t contactDistances(const HandState& state, ContactDistance* out, GraspEnergyData* data = nullptr) const;
  double contactEnergy(const HandState& state, const ContactDistance* d, std::size_t n) const;
  double potentialQualityEnergy(const HandState& state, const ContactDistance* d, std::size_t n) const;
  double softPotentialQualityEnergy(const HandState& state, const ContactDistance* d, std::size_t n) const;
  /// A virtual contact's weight in the potential-quality energies (0: it does not count).
  static double potentialWeight(const Vec3& normal, const ContactDistance& d);

  const HandModel* hand_;
  const Scene* scene_;
  int object_;
  Vec3 center_world_;
  double radius_;
  EnergyType type_;
  double friction_ = 0.0;
  bool soft_ = false;  ///< the hand has soft contacts: the potential quality is −ε of the 6-D wrench hull
};

}  // namespace eigengrasp
