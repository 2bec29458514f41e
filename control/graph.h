#pragma once
// The workers' communication graph: undirected, unweighted (a_ij in {0,1}).

#include <string>
#include <utility>
#include <vector>

#include "control/types.h"

namespace safecell::control {

class CommGraph {
 public:
  // Nodes 0..num_nodes-1; each edge {i, j} with i != j, both in range, no
  // duplicates. Throws std::invalid_argument naming the bad edge otherwise.
  // Connectivity is not required here: check it with IsConnected().
  CommGraph(int num_nodes, const std::vector<std::pair<int, int>>& edges);

  int num_nodes() const { return static_cast<int>(neighbours_.size()); }
  const std::vector<int>& neighbours(int i) const { return neighbours_[static_cast<size_t>(i)]; }
  const std::vector<std::pair<int, int>>& edges() const { return edges_; }

  Matrix Adjacency() const;  // (N x N)
  Matrix Laplacian() const;  // (N x N), L = diag(A 1) - A
  bool IsConnected() const;

  // lambda_L = lambda_min(L (x) I_{Np} + Pi*) of Theorem 1, with Pi* =
  // diag(Pi_1..Pi_N) and Pi_i selecting block i. The matrix is a direct sum
  // over (block k, component) of the N x N matrices L + e_k e_k^T, so
  // lambda_L = min_k lambda_min(L + e_k e_k^T), independent of p.
  double LambdaL() const;

 private:
  std::vector<std::vector<int>> neighbours_;
  std::vector<std::pair<int, int>> edges_;
};

// The sufficient gain condition (15): k_sigma < k_o lambda_L / (2 N^2).
struct GainCondition {
  double lambda_L = 0.0;
  double bound = 0.0;  // k_o lambda_L / (2 N^2)
  double k_sigma = 0.0;
  bool satisfied = false;
};

GainCondition CheckGainCondition(const CommGraph& graph, double k_o, double k_sigma);

}  // namespace safecell::control
