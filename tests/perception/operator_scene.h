#pragma once
// The perception tests' drawn scene: a standing avatar in the paper cell's
// cameras (the floor, her 16 parts), and the paper's camera.

#include <memory>
#include <string>
#include <vector>

#include "perception/camera_model.h"
#include "perception/renderer.h"
#include "twin/human_avatar.h"
#include "twin/human_body.h"
#include "twin/mesh_io.h"

namespace safecell::perception::testing {

inline const std::string kMeshes = std::string(SAFECELL_SOURCE_DIR) + "/assets/meshes/";

inline CameraConfig PaperCamera(const Eigen::Vector3d& p, const Eigen::Vector3d& look) {
  CameraConfig c;
  c.name = "cam";
  c.position = p;
  c.look_at = look;
  c.fov_y_rad = 55.0 * M_PI / 180.0;
  c.distortion << -0.08, 0.02, 0.001, -0.0005, 0.0;
  return c;
}

// Rendering a standing operator for a pair of cameras.
struct OperatorScene {
  explicit OperatorScene(const Eigen::Vector2d& at, twin::Vest vest_in = twin::Vest::kOrange) : vest(vest_in) {
    twin::OperatorScriptConfig s;
    s.start = at;
    s.chest_height = 1.31;
    s.actions = {{twin::OperatorAction::Kind::kPause, {}, 1.0, 5.0, "stand"}};
    avatar = std::make_unique<twin::HumanAvatar>(s, 1.75);
    pose = avatar->Pose(1.0);
    for (int i = 0; i < twin::kNumHumanParts; ++i) {
      const auto part = static_cast<twin::HumanPart>(i);
      meshes.push_back(twin::LoadMeshSet(kMeshes + "human/" + twin::ToString(part) + ".glb", twin::ToString(part)));
    }
    floor = twin::LoadMeshSet(kMeshes + "cell/floor.glb", "floor");
    for (auto& p : floor.parts)
      for (auto& v : p.vertices) v = v.cwiseProduct(Eigen::Vector3d(16, 12, 1));
  }
  std::vector<RenderItem> Items() const {
    std::vector<RenderItem> items{{&floor, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.75, 0.75, 0.72), 1}};
    for (int i = 0; i < twin::kNumHumanParts; ++i) {
      items.push_back({&meshes[static_cast<size_t>(i)], pose[static_cast<size_t>(i)],
                       twin::HumanPartColor(static_cast<twin::HumanPart>(i), vest), 10 + i});
    }
    return items;
  }
  Eigen::Vector3d chest() const { return avatar->Chest(1.0).p_WC; }
  twin::Vest vest;
  std::unique_ptr<twin::HumanAvatar> avatar;
  twin::HumanPose pose;
  std::vector<twin::MeshSet> meshes;
  twin::MeshSet floor;
};

}  // namespace safecell::perception::testing
