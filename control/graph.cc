#include "control/graph.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <stdexcept>

namespace safecell::control {

CommGraph::CommGraph(int num_nodes, const std::vector<std::pair<int, int>>& edges)
    : neighbours_(static_cast<size_t>(std::max(num_nodes, 0))) {
  if (num_nodes < 1) throw std::invalid_argument("CommGraph: need at least one node, got " + std::to_string(num_nodes));
  for (const auto& [a, b] : edges) {
    const std::string name = "edge {" + std::to_string(a) + ", " + std::to_string(b) + "}";
    if (a < 0 || b < 0 || a >= num_nodes || b >= num_nodes) {
      throw std::invalid_argument("CommGraph: " + name + " names a node outside 0.." + std::to_string(num_nodes - 1));
    }
    if (a == b) throw std::invalid_argument("CommGraph: " + name + " is a self-loop");
    auto& na = neighbours_[static_cast<size_t>(a)];
    if (std::find(na.begin(), na.end(), b) != na.end()) {
      throw std::invalid_argument("CommGraph: " + name + " is listed twice");
    }
    na.push_back(b);
    neighbours_[static_cast<size_t>(b)].push_back(a);
    edges_.emplace_back(a, b);
  }
  for (auto& n : neighbours_) std::sort(n.begin(), n.end());
}

Matrix CommGraph::Adjacency() const {
  const int n = num_nodes();
  Matrix A = Matrix::Zero(n, n);
  for (const auto& [a, b] : edges_) A(a, b) = A(b, a) = 1.0;
  return A;
}

Matrix CommGraph::Laplacian() const {
  const Matrix A = Adjacency();
  Matrix L = -A;
  L.diagonal() = A.rowwise().sum();
  return L;
}

bool CommGraph::IsConnected() const {
  std::vector<bool> seen(neighbours_.size(), false);
  std::vector<int> stack{0};
  seen[0] = true;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j : neighbours(i)) {
      if (!seen[static_cast<size_t>(j)]) {
        seen[static_cast<size_t>(j)] = true;
        stack.push_back(j);
      }
    }
  }
  return std::all_of(seen.begin(), seen.end(), [](bool s) { return s; });
}

double CommGraph::LambdaL() const {
  const Matrix L = Laplacian();
  double lambda = std::numeric_limits<double>::infinity();
  for (int k = 0; k < num_nodes(); ++k) {
    Matrix Lk = L;
    Lk(k, k) += 1.0;
    Eigen::SelfAdjointEigenSolver<Matrix> es(Lk, Eigen::EigenvaluesOnly);
    lambda = std::min(lambda, es.eigenvalues().minCoeff());
  }
  return lambda;
}

GainCondition CheckGainCondition(const CommGraph& graph, double k_o, double k_sigma) {
  GainCondition g;
  const double n = graph.num_nodes();
  g.lambda_L = graph.LambdaL();
  g.bound = k_o * g.lambda_L / (2.0 * n * n);
  g.k_sigma = k_sigma;
  g.satisfied = k_sigma < g.bound;
  return g;
}

}  // namespace safecell::control
