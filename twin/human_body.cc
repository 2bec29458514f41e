#include "twin/human_body.h"

#include "twin/shape_builder.h"

namespace safecell::twin {

const char* ToString(HumanPart part) {
  static const char* const kNames[kNumHumanParts] = {
      "pelvis",     "abdomen",    "chest",   "head",    "upper_arm_l", "upper_arm_r", "forearm_l", "forearm_r",
      "hand_l",     "hand_r",     "thigh_l", "thigh_r", "shank_l",     "shank_r",     "foot_l",    "foot_r"};
  return kNames[static_cast<int>(part)];
}

HumanBodyDims HumanBodyDims::FromStature(double H) {
  HumanBodyDims d;
  d.stature = H;
  d.hip_height = 0.530 * H;
  d.ankle_height = 0.039 * H;
  d.thigh = 0.245 * H;
  d.shank = d.hip_height - d.ankle_height - d.thigh;  // 0.246 H: closes the leg exactly
  d.foot_length = 0.152 * H;
  d.foot_width = 0.055 * H;
  d.hip_half_width = 0.5 * 0.191 * H * 0.55;  // hip joint centres lie inside the hip breadth
  d.shoulder_z = (0.818 - 0.530) * H;
  d.shoulder_half_width = 0.5 * 0.259 * H * 0.9;  // shoulder joint centres inside the biacromial breadth
  d.upper_arm = 0.186 * H;
  d.forearm = 0.146 * H;
  d.hand = 0.108 * H;
  d.chest_z = (0.750 - 0.530) * H;  // mid-chest, between the xiphoid and the nipples
  d.head_z = (0.935 - 0.530) * H;
  return d;
}

Eigen::Vector3d ChestSemiAxes(const HumanBodyDims& d) { return Eigen::Vector3d(0.115, 0.145, 0.12) * (d.stature / 1.75); }

MeshSet MakeHumanPartMesh(HumanPart part, const HumanBodyDims& d) {
  MeshSet m;
  const double s = d.stature / 1.75;  // girths scale with stature
  const Eigen::Vector3d down(0, 0, -1);
  auto add = [&](TriangleMesh t) { m.parts.push_back(std::move(t)); };
  switch (part) {
    case HumanPart::kPelvis:
      add(MakeEllipsoid("pelvis", Eigen::Vector3d(0.11, 0.17, 0.10) * s, Translation(0, 0, 0.02 * s)));
      break;
    case HumanPart::kAbdomen:
      add(MakeEllipsoid("abdomen", Eigen::Vector3d(0.10, 0.135, 0.09) * s, Translation(0, 0, 0.17 * s)));
      break;
    case HumanPart::kChest:
      // Centred on the chest point: the vest's image centroid is what the watchers measure.
      add(MakeEllipsoid("chest", ChestSemiAxes(d), Translation(0, 0, d.chest_z)));
      break;
    case HumanPart::kHead:
      add(MakeCylinder("neck", Eigen::Vector3d(0, 0, d.shoulder_z + 0.01 * s),
                       Eigen::Vector3d(0, 0, d.head_z - 0.08 * s), 0.055 * s, 0.05 * s, 16));
      add(MakeEllipsoid("head", Eigen::Vector3d(0.10, 0.08, 0.115) * s, Translation(0.01 * s, 0, d.head_z)));
      break;
    case HumanPart::kUpperArmL:
    case HumanPart::kUpperArmR:
      add(MakeCapsule("upper_arm", Eigen::Vector3d::Zero(), down * d.upper_arm, 0.045 * s, 16, 4));
      break;
    case HumanPart::kForearmL:
    case HumanPart::kForearmR:
      add(MakeCapsule("forearm", Eigen::Vector3d::Zero(), down * d.forearm, 0.037 * s, 16, 4));
      break;
    case HumanPart::kHandL:
    case HumanPart::kHandR:
      add(MakeBox("hand", Eigen::Vector3d(0.045, 0.015, 0.5 * d.hand) * 1.0, Translation(0, 0, -0.5 * d.hand)));
      break;
    case HumanPart::kThighL:
    case HumanPart::kThighR:
      add(MakeCapsule("thigh", Eigen::Vector3d::Zero(), down * d.thigh, 0.075 * s, 16, 4));
      break;
    case HumanPart::kShankL:
    case HumanPart::kShankR:
      add(MakeCapsule("shank", Eigen::Vector3d::Zero(), down * d.shank, 0.055 * s, 16, 4));
      break;
    case HumanPart::kFootL:
    case HumanPart::kFootR: {
      // Heel 0.25 of the foot length behind the ankle, toes ahead.
      const double back = 0.25 * d.foot_length, front = 0.75 * d.foot_length;
      add(MakeBox("foot", Eigen::Vector3d(0.5 * (back + front), 0.5 * d.foot_width, 0.5 * d.ankle_height),
                  Translation(0.5 * (front - back), 0, -0.5 * d.ankle_height)));
      break;
    }
  }
  return m;
}

const char* ToString(Vest vest) { return vest == Vest::kYellow ? "yellow" : "orange"; }

bool ParseVest(const std::string& name, Vest* vest) {
  if (name == "orange") *vest = Vest::kOrange;
  else if (name == "yellow") *vest = Vest::kYellow;
  else return false;
  return true;
}

Eigen::Vector3d VestColor(Vest vest) {
  // Fluorescent orange-red and yellow-green, as rendered (flat, unlit hue).
  return vest == Vest::kYellow ? Eigen::Vector3d(0.80, 1.0, 0.0) : Eigen::Vector3d(1.0, 0.45, 0.0);
}

Eigen::Vector3d HumanPartColor(HumanPart part, Vest vest) {
  switch (part) {
    case HumanPart::kChest:
      return VestColor(vest);
    case HumanPart::kHead:
    case HumanPart::kHandL:
    case HumanPart::kHandR:
      return Eigen::Vector3d(0.87, 0.72, 0.60);  // skin
    case HumanPart::kFootL:
    case HumanPart::kFootR:
      return Eigen::Vector3d(0.15, 0.15, 0.15);  // safety shoes
    default:
      return Eigen::Vector3d(0.18, 0.25, 0.45);  // work clothes
  }
}

}  // namespace safecell::twin
