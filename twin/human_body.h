#pragma once
// The operator's body: 16 rigid parts with 50th-percentile adult dimensions.
//
// Source of the numbers: segment lengths and heights as fractions of stature
// H after Drillis & Contini (1966), as tabulated in D. A. Winter,
// "Biomechanics and Motor Control of Human Movement" (4th ed., 2009, Fig. 4.1):
// hip (greater trochanter) 0.530 H, knee 0.285 H, ankle 0.039 H, shoulder
// 0.818 H, upper arm 0.186 H, forearm 0.146 H, hand 0.108 H, thigh 0.245 H,
// shank 0.246 H, foot length 0.152 H, foot width 0.055 H, shoulder width
// 0.259 H, hip width 0.191 H. H = 1.75 m by default: the 50th-percentile
// adult male stature of DIN 33402-2. Girths (limb radii, trunk depths) are
// rounded values of the same order; they shape the meshes, not the motion.
//
// Part frames: torso parts (pelvis, abdomen, chest, head) share the pelvis
// frame (origin midway between the hip joints, x forward, y left, z up);
// each limb part's frame is at its proximal joint with the limb along -z;
// feet have their frame at the ankle, x forward, sole at z = -ankle_height.

#include <array>
#include <string>

#include "twin/mesh.h"

namespace safecell::twin {

enum class HumanPart {
  kPelvis,
  kAbdomen,
  kChest,
  kHead,
  kUpperArmL,
  kUpperArmR,
  kForearmL,
  kForearmR,
  kHandL,
  kHandR,
  kThighL,
  kThighR,
  kShankL,
  kShankR,
  kFootL,
  kFootR,
};
inline constexpr int kNumHumanParts = 16;
const char* ToString(HumanPart part);

struct HumanBodyDims {
  double stature = 1.75;
  double hip_height, ankle_height, thigh, shank, foot_length, foot_width, hip_half_width;
  double shoulder_z, shoulder_half_width, upper_arm, forearm, hand;
  double chest_z;  // the chest point (the operator's position) above the hip joints
  double head_z;   // head centre above the hip joints
  static HumanBodyDims FromStature(double stature);
};

// The chest part's ellipsoid semi-axes (x forward, y left, z up), m: the
// high-visibility vest the watchers see, centred on the chest point.
Eigen::Vector3d ChestSemiAxes(const HumanBodyDims& dims);

// The part's surface in its own frame (closed convex pieces).
MeshSet MakeHumanPartMesh(HumanPart part, const HumanBodyDims& dims);
// The high-visibility vest a person wears (EN ISO 20471's two fluorescent
// colours): the watchers tell persons apart by it.
enum class Vest { kOrange, kYellow };
inline constexpr int kNumVests = 2;
const char* ToString(Vest vest);
// Parses "orange" / "yellow"; false for anything else.
bool ParseVest(const std::string& name, Vest* vest);
Eigen::Vector3d VestColor(Vest vest);

// Display colour: the vest on the chest (the upper torso), skin, shoes, clothes.
Eigen::Vector3d HumanPartColor(HumanPart part, Vest vest = Vest::kOrange);

}  // namespace safecell::twin
