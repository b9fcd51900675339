// The per-axis embedding QP: min sum_k w_k (x_k - t_k)^2 subject to difference constraints
// x_i - x_j >= c (or == c). Internal to the Embedding stage.
#pragma once

#include <Eigen/Core>

#include <utility>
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

// The longest paths positive_cycle computes (from a virtual source joined to every variable by
// 0), kept while rows are added: a row relaxes only what it lifts, so checking that it keeps
// the rows free of positive cycles costs what it changes, not passes over every row. Rows are
// numbered as given, then on in the order added. A system within positive_cycle's margin of a
// cycle may be judged differently from it.
class DifferencePotential {
 public:
  // rows over n variables.
  DifferencePotential(int n, const std::vector<DifferenceRow>& rows);
  // Adds `rows` when the rows so far and they have no positive cycle (true). Else nothing
  // changes (false, always when the first rows had one) and `cycle`, if given, holds the
  // numbers of the rows of one (not when the first rows had one).
  bool add(const std::vector<DifferenceRow>& rows, std::vector<int>* cycle = nullptr);
  // Takes back the rows of the last add() that returned true.
  void undo();

 private:
  struct Out {
    int to;
    double weight;
    int row;
  };
  // false: a positive cycle through the new edge, its rows in `cycle`
  bool add_edge(int from, int to, double weight, int row, std::vector<int>* cycle);
  std::vector<std::vector<Out>> out_;               // #n edges j -> i of weight lower per row
  std::vector<double> dist_;                        // #n
  std::vector<std::pair<int, int>> pred_;           // #n (variable, row) that last lifted each
  int rows_ = 0;                                    // rows so far
  std::vector<std::pair<int, double>> changed_;     // last add(): (variable, its dist before)
  std::vector<int> pushed_;                         // last add(): the tail of each edge
  std::vector<int> queue_;
  std::vector<char> queued_;
  bool feasible_ = true;
};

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
