// The stages' side of detail/unit_scale.h: a Solution at another scale. solve() works at unit
// scale and returns its Solution in the mesh's own units; the stages after it take that Solution
// at unit scale again and scale back what they return in world units.
#pragma once

#include "polycube/solve.h"

namespace polycube {

// `solution` with what it holds in world units times 2^exponent: its mesh (a new input), the
// fixed frame among its options and its embedding's frame. Everything else is in local units.
Solution scaled(const Solution& solution, int exponent);

// detail::unit_exponent of the mesh `solution` was solved from; 0 without one.
int unit_exponent(const Solution& solution);

}  // namespace polycube
