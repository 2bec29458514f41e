#pragma once
// A compact z-buffer rasterizer (no OpenGL: headless and deterministic
// always, and fast enough at 640 x 480): world meshes -> an RGB image with
// flat Lambert shading and per-object colours, a depth image and an instance
// mask. Vertices are projected once per frame through the camera's OpenCV
// distortion model; triangles are filled linearly between their projected
// corners, depth interpolated as 1/z (perspective-correct); triangles that
// cross the near plane are clipped in the camera frame.

#include <opencv2/core.hpp>
#include <vector>

#include "perception/camera_model.h"
#include "twin/mesh.h"

namespace safecell::perception {

struct RenderItem {
  const twin::MeshSet* mesh = nullptr;  // in the body frame
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d rgb = Eigen::Vector3d::Constant(0.7);  // in [0, 1]
  int instance = 0;  // > 0, written to the mask
};

struct RenderedImage {
  cv::Mat bgr;       // CV_8UC3
  cv::Mat depth;     // CV_32FC1, m along the optical axis; +inf where nothing
  cv::Mat instance;  // CV_16UC1, 0 where nothing
};

// A partial render: every pixel inside `rect`, and outside it only the
// pixels (x, y) with (x - offset) mod step < run and the same for y (the
// auto-exposure's metering grid, image_noise.h; run > 1: each grid pixel's
// samples, SampleCameraConfig). Each pixel drawn has exactly the value a
// whole render gives it (every pixel is decided on its own, from its own
// centre); the others are left as the output held them (the background
// when the output was empty or of another size). run = 0: no grid, the rect only.
struct RenderRegion {
  cv::Rect rect;
  int step = 8, offset = 4, run = 1;
  bool OnGrid(int n) const { return ((n - offset) % step + step) % step < run; }
  bool has_grid() const { return run > 0; }
  // The same region in the samples of a camera with `samples` per pixel along each axis.
  RenderRegion Sampled(int samples) const {
    return {cv::Rect(rect.x * samples, rect.y * samples, rect.width * samples, rect.height * samples), step * samples,
            offset * samples, run * samples};
  }
};

// The box mean of each pixel's S x S samples (`fine`, S times `coarse`'s
// size, CV_8UC3), rounded to the nearest level, into `coarse`: every pixel,
// or only `region`'s.
void AverageSamples(const cv::Mat& fine, int samples, cv::Mat* coarse, const RenderRegion* region = nullptr);

struct RenderStats {
  long triangles_in = 0, triangles_drawn = 0, clipped = 0;
};

class Renderer {
 public:
  explicit Renderer(double near_m = 0.05) : near_(near_m) {}
  // Draws `items` over `background` (a previous render of the static part of
  // the scene with the same camera: its colour, depth and mask are kept), or
  // over an empty scene when `background` is null.
  // `with_mask` false leaves out->instance empty (the watchers' detection
  // does not read it; it is for tests and debug images).
  // `region`, when given, draws only its pixels (RenderRegion).
  // `item_bounds`, when given, receives each item's footprint: the pixel box
  // of its projected vertices (clipped to the image; empty when off it; the
  // whole image when a vertex lies behind the near plane). The renderer
  // fills a triangle between its projected corners, so no pixel of the item
  // lies outside it, lens distortion or not.
  RenderStats Render(const CameraModel& camera, const std::vector<RenderItem>& items, RenderedImage* out,
                     const RenderedImage* background = nullptr, bool with_mask = true,
                     const RenderRegion* region = nullptr, std::vector<cv::Rect>* item_bounds = nullptr);
  // The items' footprints alone (as Render gives them), without drawing.
  void Footprints(const CameraModel& camera, const std::vector<RenderItem>& items, std::vector<cv::Rect>* bounds);

 private:
  // The triangle's pixel bounding box clipped to the image (empty: false).
  static bool Bounds(const Eigen::Vector2d uv[3], int W, int H, int* x0, int* x1, int* y0, int* y1);
  // The region's pixels of `from` into `out` (both of one size).
  static void CopyRegion(const RenderedImage& from, const RenderRegion& region, bool with_mask, RenderedImage* out);
  // Whether the box [x0, x1] x [y0, y1] holds a pixel of the region.
  static bool Touches(const RenderRegion& region, int x0, int x1, int y0, int y1);
  // `box`: the triangle's Bounds, known to touch `region` (null: found here).
  void Raster(const Eigen::Vector2d uv[3], const double z[3], const cv::Vec3b& color, uint16_t instance,
              RenderedImage* out, bool with_mask, const RenderRegion* region, const int* box = nullptr) const;
  double near_;
  // Scratch, kept between frames: all vertices in the camera frame, the
  // first vertex of each (item, part), those in front of the near plane,
  // each vertex's index among them, and their pixels.
  std::vector<Eigen::Vector3d> p_C_;
  std::vector<size_t> base_;
  std::vector<Eigen::Vector3d> front_;
  std::vector<size_t> front_index_;
  std::vector<Eigen::Vector2d> uv_;
  // The items' vertices into p_C_ (base_ their parts' first), those in front into uv_ (front_index_).
  void Project(const CameraModel& camera, const std::vector<RenderItem>& items);
  void ItemBounds(const CameraModel& camera, const std::vector<RenderItem>& items, std::vector<cv::Rect>* bounds) const;
};

}  // namespace safecell::perception
