#include "perception/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace safecell::perception {

namespace {

// The part of triangle (a, b, c) (camera frame) in front of z = near, as a
// polygon of up to 4 vertices (Sutherland-Hodgman against one plane).
int ClipNear(const Eigen::Vector3d in[3], double near, Eigen::Vector3d out[4]) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& p = in[i];
    const Eigen::Vector3d& q = in[(i + 1) % 3];
    const bool p_in = p.z() > near, q_in = q.z() > near;
    if (p_in) out[n++] = p;
    if (p_in != q_in) out[n++] = p + (q - p) * ((near - p.z()) / (q.z() - p.z()));
  }
  return n;
}

}  // namespace

bool Renderer::Bounds(const Eigen::Vector2d uv[3], int W, int H, int* x0, int* x1, int* y0, int* y1) {
  const double lo_x = std::min({uv[0].x(), uv[1].x(), uv[2].x()}), hi_x = std::max({uv[0].x(), uv[1].x(), uv[2].x()});
  const double lo_y = std::min({uv[0].y(), uv[1].y(), uv[2].y()}), hi_y = std::max({uv[0].y(), uv[1].y(), uv[2].y()});
  if (!(lo_x <= W && hi_x >= -1.0 && lo_y <= H && hi_y >= -1.0)) return false;  // off the image, or not finite
  // Clamped before the conversion (a corner far off the image is no int).
  *x0 = static_cast<int>(std::floor(std::max(lo_x, 0.0)));
  *x1 = static_cast<int>(std::ceil(std::min(hi_x, W - 1.0)));
  *y0 = static_cast<int>(std::floor(std::max(lo_y, 0.0)));
  *y1 = static_cast<int>(std::ceil(std::min(hi_y, H - 1.0)));
  return *x0 <= *x1 && *y0 <= *y1;
}

namespace {
// The first n >= lo on the region's grid.
int FirstOnGrid(int lo, const RenderRegion& g) {
  const int m = ((lo - g.offset) % g.step + g.step) % g.step;
  return m < g.run ? lo : lo + g.step - m;
}

// The next n on the region's grid after n, itself on it.
int NextOnGrid(int n, const RenderRegion& g) { return g.run == 1 ? n + g.step : FirstOnGrid(n + 1, g); }

// f(x, y) for each grid pixel of a W x H image outside the region's rect.
template <class F>
void ForEachGridPixelOutside(const RenderRegion& g, const cv::Rect& rect, int W, int H, F f) {
  if (!g.has_grid()) return;
  for (int y = FirstOnGrid(0, g); y < H; y = FirstOnGrid(y + 1, g)) {
    for (int x = FirstOnGrid(0, g); x < W; x = FirstOnGrid(x + 1, g)) {
      if (!rect.contains(cv::Point(x, y))) f(x, y);
    }
  }
}
}  // namespace

bool Renderer::Touches(const RenderRegion& region, int x0, int x1, int y0, int y1) {
  const cv::Rect& r = region.rect;
  if (x0 < r.x + r.width && x1 >= r.x && y0 < r.y + r.height && y1 >= r.y) return true;
  return region.has_grid() && FirstOnGrid(x0, region) <= x1 && FirstOnGrid(y0, region) <= y1;
}

void Renderer::CopyRegion(const RenderedImage& from, const RenderRegion& region, bool with_mask, RenderedImage* out) {
  const cv::Rect r = region.rect & cv::Rect(0, 0, from.bgr.cols, from.bgr.rows);
  if (!r.empty()) {
    from.bgr(r).copyTo(out->bgr(r));
    from.depth(r).copyTo(out->depth(r));
    if (with_mask) from.instance(r).copyTo(out->instance(r));
  }
  ForEachGridPixelOutside(region, r, from.bgr.cols, from.bgr.rows, [&](int x, int y) {
    out->bgr.at<cv::Vec3b>(y, x) = from.bgr.at<cv::Vec3b>(y, x);
    out->depth.at<float>(y, x) = from.depth.at<float>(y, x);
    if (with_mask) out->instance.at<uint16_t>(y, x) = from.instance.at<uint16_t>(y, x);
  });
}

void AverageSamples(const cv::Mat& fine, int S, cv::Mat* coarse, const RenderRegion* region) {
  const int W = fine.cols / S, H = fine.rows / S, n = S * S;
  coarse->create(H, W, CV_8UC3);
  auto average = [&](int x, int y) {
    int sum[3] = {0, 0, 0};
    for (int j = 0; j < S; ++j) {
      const auto* row = fine.ptr<cv::Vec3b>(S * y + j) + S * x;
      for (int i = 0; i < S; ++i)
        for (int c = 0; c < 3; ++c) sum[c] += row[i][c];
    }
    auto& out = coarse->at<cv::Vec3b>(y, x);
    for (int c = 0; c < 3; ++c) out[c] = static_cast<uchar>((sum[c] + n / 2) / n);
  };
  if (!region) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) average(x, y);
    return;
  }
  const cv::Rect r = region->rect & cv::Rect(0, 0, W, H);
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) average(x, y);
  ForEachGridPixelOutside(*region, r, W, H, average);
}

void Renderer::Raster(const Eigen::Vector2d uv[3], const double z[3], const cv::Vec3b& color, uint16_t instance,
                      RenderedImage* out, bool with_mask, const RenderRegion* region, const int* box) const {
  const int W = out->bgr.cols, H = out->bgr.rows;
  const double area = (uv[1] - uv[0]).x() * (uv[2] - uv[0]).y() - (uv[1] - uv[0]).y() * (uv[2] - uv[0]).x();
  if (std::abs(area) < 1e-12 || !std::isfinite(area)) return;
  int x0, x1, y0, y1;
  if (box) {  // the caller's Bounds, which touched the region
    x0 = box[0], x1 = box[1], y0 = box[2], y1 = box[3];
  } else {
    if (!Bounds(uv, W, H, &x0, &x1, &y0, &y1)) return;
    if (region && !Touches(*region, x0, x1, y0, y1)) return;
  }
  const double inv_area = 1.0 / area;
  const double iz0 = 1.0 / z[0], iz1 = 1.0 / z[1], iz2 = 1.0 / z[2];
  // Barycentric weights as affine functions of the pixel centre,
  // w_k(x, y) = a_k x + b_k y + c_k, evaluated at each pixel on its own (a
  // partial render gives a pixel the value a whole one does).
  auto coeffs = [&](int i, int j, double* a, double* b, double* c) {
    // Weight of the vertex opposite edge (i, j): cross(v_j - v_i, p - v_i) / area.
    *a = -(uv[j].y() - uv[i].y()) * inv_area;
    *b = (uv[j].x() - uv[i].x()) * inv_area;
    *c = -(*a * uv[i].x() + *b * uv[i].y());
  };
  double a0, b0, c0, a1, b1, c1, a2, b2, c2;
  coeffs(1, 2, &a0, &b0, &c0);
  coeffs(2, 0, &a1, &b1, &c1);
  coeffs(0, 1, &a2, &b2, &c2);
  // 1/z is affine in the pixel too.
  const double az = a0 * iz0 + a1 * iz1 + a2 * iz2, bz = b0 * iz0 + b1 * iz1 + b2 * iz2,
               cz = c0 * iz0 + c1 * iz1 + c2 * iz2;
  constexpr double kEps = -1e-12;  // pixel centres on an edge belong to both triangles
  // A partial render visits only the rect's rows and the grid's.
  int next_grid_row = region && region->has_grid() ? FirstOnGrid(y0, *region) : std::numeric_limits<int>::max();
  const int first_row = region ? std::max(y0, std::min(region->rect.y, next_grid_row)) : y0;
  for (int y = first_row; y <= y1; ++y) {
    const bool in_rows = region && y >= region->rect.y && y < region->rect.y + region->rect.height;
    if (region && !in_rows && y != next_grid_row) {
      // Neither in the rect nor on the grid: on to whichever comes first.
      const int rect_row = y < region->rect.y ? region->rect.y : y1 + 1;
      y = std::min(next_grid_row, rect_row) - 1;
      continue;
    }
    const double py = y;  // OpenCV convention: pixel (x, y) is centred at integer coordinates
    const double r0 = b0 * py + c0, r1 = b1 * py + c1, r2 = b2 * py + c2, rz = bz * py + cz;
    auto* bgr = out->bgr.ptr<cv::Vec3b>(y);
    auto* depth = out->depth.ptr<float>(y);
    auto* inst = with_mask ? out->instance.ptr<uint16_t>(y) : nullptr;
    auto fill = [&](int x) {
      const double px = x;
      if (a0 * px + r0 < kEps || a1 * px + r1 < kEps || a2 * px + r2 < kEps) return;
      const float zz = static_cast<float>(1.0 / (az * px + rz));
      if (zz >= depth[x]) return;
      depth[x] = zz;
      bgr[x] = color;
      if (inst) inst[x] = instance;
    };
    if (!region) {
      for (int x = x0; x <= x1; ++x) fill(x);
      continue;
    }
    // A partial render: the rect's pixels in this row, and the grid's
    // outside it when the row is on the grid (each pixel is its own, so
    // the order they are drawn in changes nothing).
    const cv::Rect& r = region->rect;
    const int xa = std::max(x0, r.x), xb = std::min(x1, r.x + r.width - 1);
    if (in_rows) {
      for (int x = xa; x <= xb; ++x) fill(x);
    }
    if (y != next_grid_row) continue;
    next_grid_row = NextOnGrid(y, *region);
    for (int x = FirstOnGrid(x0, *region); x <= x1; x = NextOnGrid(x, *region)) {
      if (in_rows && x >= xa && x <= xb) continue;  // drawn above
      fill(x);
    }
  }
}

RenderStats Renderer::Render(const CameraModel& camera, const std::vector<RenderItem>& items, RenderedImage* out,
                             const RenderedImage* background, bool with_mask, const RenderRegion* region,
                             std::vector<cv::Rect>* item_bounds) {
  const int W = camera.config().width, H = camera.config().height;
  const bool reuse = region && background && out->bgr.size() == background->bgr.size() &&
                     out->bgr.type() == background->bgr.type() && out->depth.size() == background->depth.size() &&
                     out->depth.type() == background->depth.type() &&
                     (!with_mask || (out->instance.size() == background->instance.size() &&
                                     out->instance.type() == background->instance.type()));
  if (reuse) {
    CopyRegion(*background, *region, with_mask, out);  // the rest of `out` stays as it was
  } else if (background) {
    background->bgr.copyTo(out->bgr);
    background->depth.copyTo(out->depth);
    if (with_mask) background->instance.copyTo(out->instance);
  } else {
    out->bgr.create(H, W, CV_8UC3);
    out->bgr.setTo(cv::Scalar(235, 235, 235));  // light background (walls, far away)
    out->depth.create(H, W, CV_32FC1);
    out->depth.setTo(static_cast<double>(std::numeric_limits<float>::infinity()));
    if (with_mask) {
      out->instance.create(H, W, CV_16UC1);
      out->instance.setTo(0);
    }
  }
  if (!with_mask) out->instance.release();
  RenderStats stats;

  Project(camera, items);
  if (item_bounds) ItemBounds(camera, items, item_bounds);
  const std::vector<size_t>& base = base_;
  const std::vector<size_t>& front_index = front_index_;

  const Eigen::Vector3d light_W = Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
  size_t k = 0;
  for (const RenderItem& it : items) {
    for (const auto& part : it.mesh->parts) {
      const size_t b = base[k++];
      for (const auto& t : part.triangles) {
        ++stats.triangles_in;
        const size_t i0 = b + static_cast<size_t>(t(0)), i1 = b + static_cast<size_t>(t(1)),
                     i2 = b + static_cast<size_t>(t(2));
        // By reference: a copy of the corners onto the stack, read back in
        // other widths, stalled the loads (store forwarding) and cost a
        // quarter of the frame.
        const Eigen::Vector3d &p0 = p_C_[i0], &p1 = p_C_[i1], &p2 = p_C_[i2];
        // Back faces (closed meshes): the camera sees the inside.
        const Eigen::Vector3d n_C = (p1 - p0).cross(p2 - p0);
        if (n_C.dot(p0) >= 0.0) continue;
        const int n_front = (p0.z() > near_) + (p1.z() > near_) + (p2.z() > near_);
        if (n_front == 0) continue;
        int box[4];  // x0, x1, y0, y1
        if (region && n_front == 3) {  // nothing of the region under it: not shaded at all
          const Eigen::Vector2d uv[3] = {uv_[front_index[i0]], uv_[front_index[i1]], uv_[front_index[i2]]};
          if (!Bounds(uv, W, H, &box[0], &box[1], &box[2], &box[3]) || !Touches(*region, box[0], box[1], box[2], box[3]))
            continue;
        }
        // Flat shading in the world frame.
        const Eigen::Vector3d n_W = (camera.X_WC().linear() * n_C).normalized();
        const double shade = 0.35 + 0.65 * std::max(0.0, n_W.dot(light_W));
        const cv::Vec3b color(static_cast<uchar>(std::clamp(255.0 * it.rgb.z() * shade, 0.0, 255.0)),
                              static_cast<uchar>(std::clamp(255.0 * it.rgb.y() * shade, 0.0, 255.0)),
                              static_cast<uchar>(std::clamp(255.0 * it.rgb.x() * shade, 0.0, 255.0)));
        const uint16_t inst = static_cast<uint16_t>(it.instance);
        if (n_front == 3) {
          const Eigen::Vector2d uv[3] = {uv_[front_index[i0]], uv_[front_index[i1]], uv_[front_index[i2]]};
          const double z[3] = {p0.z(), p1.z(), p2.z()};
          Raster(uv, z, color, inst, out, with_mask, region, region ? box : nullptr);
          ++stats.triangles_drawn;
          continue;
        }
        // Crosses the near plane: clip, project the new polygon, fan it.
        const Eigen::Vector3d tri[3] = {p0, p1, p2};
        Eigen::Vector3d poly[4];
        const int n = ClipNear(tri, near_, poly);
        std::vector<Eigen::Vector2d> puv;
        camera.ProjectCamera(std::vector<Eigen::Vector3d>(poly, poly + n), &puv);
        for (int f = 1; f + 1 < n; ++f) {
          const Eigen::Vector2d uv[3] = {puv[0], puv[static_cast<size_t>(f)], puv[static_cast<size_t>(f + 1)]};
          const double z[3] = {poly[0].z(), poly[f].z(), poly[f + 1].z()};
          Raster(uv, z, color, inst, out, with_mask, region);
        }
        ++stats.clipped;
        ++stats.triangles_drawn;
      }
    }
  }
  return stats;
}

void Renderer::Project(const CameraModel& camera, const std::vector<RenderItem>& items) {
  // All vertices to the camera frame, then one projection for those in front.
  p_C_.clear();
  base_.clear();
  for (const RenderItem& it : items) {
    const Eigen::Isometry3d X_CB = camera.X_CW() * it.X_WB;
    for (const auto& part : it.mesh->parts) {
      base_.push_back(p_C_.size());
      for (const auto& v : part.vertices) p_C_.push_back(X_CB * v);
    }
  }
  front_.clear();
  front_index_.resize(p_C_.size());
  for (size_t i = 0; i < p_C_.size(); ++i) {
    const bool in_front = p_C_[i].z() > near_;
    front_index_[i] = in_front ? front_.size() : static_cast<size_t>(-1);
    if (in_front) front_.push_back(p_C_[i]);
  }
  camera.ProjectCamera(front_, &uv_);
}

void Renderer::ItemBounds(const CameraModel& camera, const std::vector<RenderItem>& items,
                          std::vector<cv::Rect>* bounds) const {
  const int W = camera.config().width, H = camera.config().height;
  const cv::Rect image(0, 0, W, H);
  bounds->assign(items.size(), cv::Rect());
  size_t k = 0;
  for (size_t n = 0; n < items.size(); ++n) {
    double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
    bool whole = false;
    for (const auto& part : items[n].mesh->parts) {
      const size_t b = base_[k++];
      for (size_t v = 0; v < part.vertices.size() && !whole; ++v) {
        const size_t f = front_index_[b + v];
        if (f == static_cast<size_t>(-1) || !uv_[f].allFinite()) {
          whole = true;  // clipped triangles get corners of their own: no bound from these
          break;
        }
        lo_x = std::min(lo_x, uv_[f].x()), hi_x = std::max(hi_x, uv_[f].x());
        lo_y = std::min(lo_y, uv_[f].y()), hi_y = std::max(hi_y, uv_[f].y());
      }
    }
    if (whole) {
      (*bounds)[n] = image;
    } else if (lo_x <= hi_x && lo_x <= W && hi_x >= -1.0 && lo_y <= H && hi_y >= -1.0) {
      // As Bounds does for a triangle: the pixels whose centres the box may hold.
      const int x0 = static_cast<int>(std::floor(std::max(lo_x, 0.0)));
      const int x1 = static_cast<int>(std::ceil(std::min(hi_x, W - 1.0)));
      const int y0 = static_cast<int>(std::floor(std::max(lo_y, 0.0)));
      const int y1 = static_cast<int>(std::ceil(std::min(hi_y, H - 1.0)));
      (*bounds)[n] = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & image;
    }
  }
}

void Renderer::Footprints(const CameraModel& camera, const std::vector<RenderItem>& items,
                          std::vector<cv::Rect>* bounds) {
  Project(camera, items);
  ItemBounds(camera, items, bounds);
}

}  // namespace safecell::perception
