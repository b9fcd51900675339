// The per-axis embedding QP: min sum_k w_k (x_k - t_k)^2 subject to difference constraints
// x_i - x_j >= c (or == c). Internal to the Embedding stage.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace polycube::detail {

// x[i] - x[j] >= lower, or == lower when `equal`. `tag` is the caller's id for reporting.
struct DifferenceRow {
  int i = -1, j = -1;
  double lower = 0.0;
  bool equal = false;
  int tag = -1;
};

struct DifferenceQP {
  Eigen::VectorXd targets;  // #n
  Eigen::VectorXd weights;  // #n, all > 0
  std::vector<DifferenceRow> rows;
};

// Rows (indices into qp.rows) of a cycle whose constraints force x_i > x_i, i.e. a positive
// cycle in the graph with an edge j -> i of weight `lower` per row; empty when feasible.
// Equalities count as two opposite rows. Bellman-Ford with a FIFO queue (SPFA).
std::vector<int> positive_cycle(int n, const std::vector<DifferenceRow>& rows);

struct DifferenceSolve {
  Eigen::VectorXd x;        // #n
  bool unconstrained = false;  // x == targets: no constraint was active
  bool polished = false;        // x is the exact optimum of the identified active set
};

// Solves a feasible problem (check positive_cycle first): the unconstrained optimum when it is
// feasible, else ALGLIB's sparse IPM followed by an exact re-solve on the active set.
DifferenceSolve solve_difference_qp(const DifferenceQP& qp);

// Largest violation max(0, lower - (x_i - x_j)) (both sides for equalities) over the rows.
double max_violation(const std::vector<DifferenceRow>& rows, const Eigen::VectorXd& x);

}  // namespace polycube::detail
