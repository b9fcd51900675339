// QuadMesh (paper Sec. 6.2), the stage's steps in order; each has its own file: quad_layout.cpp
// (the cells and their refinement), pull_back.cpp, untangle_quads.cpp, quad_quality.cpp.
#include "polycube/quad_mesh.h"

#include "detail/stage_timer.h"
#include "detail/unit_scale.h"
#include "scaled_solution.h"

#include <algorithm>
#include <cmath>

namespace polycube {

QuadMeshResult quad_mesh(const Solution& solution, const QuadMeshOptions& options) {
  if (const int k = unit_exponent(solution)) {  // at unit scale, the world positions scaled back
    QuadMeshResult r = quad_mesh(scaled(solution, k), options);
    r.mesh.V = detail::scaled(r.mesh.V, -k);
    r.surface.V_mesh = detail::scaled(r.surface.V_mesh, -k);
    return r;
  }
  QuadMeshResult result;
  detail::StageTimer timer(result.time_ms);
  int stage = 0;
  const int stages = options.measure ? 7 : 6;
  const auto lap = [&](const char* name) {
    timer.lap(name);
    options.progress(++stage, stages);
  };
  const QuadUntangleOptions& u = options.untangle;
  if (options.refine.level < 0 || options.refine.level > 8 || options.faces < 0 || u.rings < 0 || u.rounds < 0 ||
      u.sweeps < 0 || u.plane_rings < 0 || u.passes < 0 || !(u.crease_angle >= 0 && u.crease_angle < 180)) {
    result.report.add({ErrorCode::InvalidArgument, "level must be in 0..8, faces and the untangling's rings, "
                       "rounds, sweeps, passes and plane rings >= 0, its crease angle in [0, 180) degrees",
                       {}, {}, {}, {}, {}});
    return result;
  }
  if (options.faces > options.max_faces) {
    result.report.add({ErrorCode::InvalidArgument, "faces must be at most max_faces " +
                       std::to_string(options.max_faces), {}, {}, {}, {}, {}});
    return result;
  }
  IntegerPolycubeOptions grid = options.grid;
  if (options.faces > 0)
    grid.cells = std::max(1, int(std::lround(options.faces / std::pow(4.0, options.refine.level))));
  IntegerPolycubeResult integer = integer_polycube(solution, grid);
  result.cube = std::move(integer.cube);
  result.report = std::move(integer.report);
  lap("integer");
  if (!result.report.ok()) return result;
  const double fine_faces = double(result.cube.cells) * std::pow(4.0, options.refine.level);
  if (fine_faces > double(options.max_faces)) {
    result.report.add({ErrorCode::InvalidArgument, "level " + std::to_string(options.refine.level) +
                       " would make " + std::to_string(std::llround(fine_faces)) +
                       " quads, more than max_faces " + std::to_string(options.max_faces),
                       {}, {}, {}, {}, {}});
    return result;
  }

  ParameterizationOptions map = options.param;
  map.untangle.heartbeat = map.relax.heartbeat = Heartbeat(options.progress, stage, stages);
  ParameterizationResult param = parameterize_on_grid(solution, result.cube, map);
  // Where rounding changed a face too much for a bijective map onto it with the input's arcs
  // where they are (cow: a notch of a fifth of a cell made a whole one, an arc vertex 0.2 cells
  // from it joined to one beyond it), the grid points go onto the solution's polycube instead.
  result.onto_solution = !param.report.ok();
  if (result.onto_solution) {
    ParameterizationResult own = parameterize(solution, map);
    if (!own.report.ok()) {
      result.report = std::move(param.report);
      return result;
    }
    param = std::move(own);
  }
  lap("param");

  const QuadLayout coarse = quad_layout(result.cube);
  lap("layout");
  QuadLayout fine = refine_layout(coarse, result.cube, options.refine);
  lap("refine");
  QuadMesh& mesh = result.mesh;
  mesh.V_polycube = fine.V;
  if (result.onto_solution) fine.V = onto_polycube(fine, result.cube, solution.polycube);
  mesh.V = pull_back(fine, param.param);
  mesh.Q = fine.Q;
  mesh.face_patch = fine.face_patch;
  mesh.node_vertex = fine.node_vertex;
  mesh.coarse_faces = int(coarse.Q.rows());
  lap("pull_back");
  QuadUntangleOptions untangle = options.untangle;
  untangle.heartbeat = Heartbeat(options.progress, stage, stages);
  if (untangle.enabled) untangle_quads(mesh, param.param, untangle);
  lap("untangle");
  if (options.measure) {
    const SolveInput& in = *solution.input;  // integer_polycube refused a Solution without one
    result.quality = quad_quality(mesh.V, mesh.Q, in.V, outward_faces(in.V, in.F));  // turned_over needs sides
    lap("quality");
  }
  result.surface = std::move(param.param);
  return result;
}

}  // namespace polycube
