#include "perception/association.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>

namespace safecell::perception {

double PixelMahalanobis2(const CameraModel& camera, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& P_W,
                         const Eigen::Vector2d& uv, double sigma_px) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if ((camera.X_CW() * p_W).z() <= 0.05) return kInf;
  const Eigen::Vector2d uv0 = camera.ProjectWorld(p_W);
  // The projection's Jacobian by central differences (1 mm: the distortion
  // polynomial is smooth at that scale).
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-3;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d a = p_W, b = p_W;
    a[k] += h;
    b[k] -= h;
    J.col(k) = (camera.ProjectWorld(a) - camera.ProjectWorld(b)) / (2.0 * h);
  }
  const Eigen::Matrix2d S = J * P_W * J.transpose() + sigma_px * sigma_px * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d y = uv - uv0;
  return y.dot(S.ldlt().solve(y));
}

namespace {

void Search(const std::vector<std::vector<double>>& cost, double unassigned, size_t row, std::vector<char>* used,
            std::vector<int>* current, double total, double* best_total, std::vector<int>* best) {
  if (total >= *best_total) return;
  if (row == cost.size()) {
    *best_total = total;
    *best = *current;
    return;
  }
  (*current)[row] = -1;
  Search(cost, unassigned, row + 1, used, current, total + unassigned, best_total, best);
  for (size_t c = 0; c < cost[row].size(); ++c) {
    if ((*used)[c] || !(cost[row][c] < unassigned)) continue;
    (*used)[c] = 1;
    (*current)[row] = static_cast<int>(c);
    Search(cost, unassigned, row + 1, used, current, total + cost[row][c], best_total, best);
    (*used)[c] = 0;
  }
  (*current)[row] = -1;
}

}  // namespace

std::vector<int> AssignMinCost(const std::vector<std::vector<double>>& cost, double unassigned) {
  const size_t rows = cost.size();
  size_t cols = 0;
  for (const auto& r : cost) cols = std::max(cols, r.size());
  std::vector<int> best(rows, -1);
  if (rows == 0 || cols == 0) return best;
  if (rows <= 7) {
    std::vector<char> used(cols, 0);
    std::vector<int> current(rows, -1);
    double best_total = std::numeric_limits<double>::infinity();
    Search(cost, unassigned, 0, &used, &current, 0.0, &best_total, &best);
    return best;
  }
  // Many tracks: nearest pairs first.
  struct Pair {
    double c;
    size_t r, k;
  };
  std::vector<Pair> pairs;
  for (size_t r = 0; r < rows; ++r)
    for (size_t k = 0; k < cost[r].size(); ++k)
      if (cost[r][k] < unassigned) pairs.push_back({cost[r][k], r, k});
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.c < b.c; });
  std::vector<char> row_done(rows, 0), col_done(cols, 0);
  for (const Pair& p : pairs) {
    if (row_done[p.r] || col_done[p.k]) continue;
    row_done[p.r] = col_done[p.k] = 1;
    best[p.r] = static_cast<int>(p.k);
  }
  return best;
}

}  // namespace safecell::perception
