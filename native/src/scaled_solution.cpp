#include "scaled_solution.h"

#include "detail/unit_scale.h"

#include <cmath>

namespace polycube {

Frame scaled(const Frame& frame, int exponent) {
  Frame out = frame;
  out.scale = std::ldexp(frame.scale, exponent);
  out.translation = frame.translation.unaryExpr([exponent](double x) { return std::ldexp(x, exponent); });
  return out;
}

Solution scaled(const Solution& solution, int exponent) {
  Solution out = solution;
  out.embedding.frame = scaled(solution.embedding.frame, exponent);
  if (solution.input) {
    SolveInput in = *solution.input;
    in.V = detail::scaled(in.V, exponent);
    if (in.options.embedding.frame) in.options.embedding.frame = scaled(*in.options.embedding.frame, exponent);
    out.input = std::make_shared<const SolveInput>(std::move(in));
  }
  return out;
}

int unit_exponent(const Solution& solution) {
  return solution.input ? detail::unit_exponent(solution.input->V, solution.input->F) : 0;
}

}  // namespace polycube
