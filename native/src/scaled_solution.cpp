#include "scaled_solution.h"

#include "detail/unit_scale.h"

#include <memory>

namespace polycube {

Solution scaled(const Solution& solution, int exponent) {
  Solution out = solution;
  out.embedding.frame = solution.embedding.frame.scaled(exponent);
  if (solution.input) {
    SolveInput in = *solution.input;
    in.V = detail::scaled(in.V, exponent);
    if (in.options.embedding.frame) in.options.embedding.frame = in.options.embedding.frame->scaled(exponent);
    out.input = std::make_shared<const SolveInput>(std::move(in));
  }
  return out;
}

int unit_exponent(const Solution& solution) {
  return solution.input ? detail::unit_exponent(solution.input->V, solution.input->F) : 0;
}

}  // namespace polycube
