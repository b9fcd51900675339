// Embedding and validity timings on pillar grids of about 10, 100, 1,000 and 10,000 patches.
//   EmbeddingQP      embed() with perturbed target offsets, so that many sign constraints are
//                    active and the three QPs go through the sparse IPM and the exact polish
//                    (one round: targets, constraints, 3 QPs, one validity check)
//   EmbeddingFit     embed() of the undeformed mesh with the default options (frame fit over six
//                    permutations, plane targets, unconstrained fast path, validity check)
//   EmbeddingRounds  embed() with target offsets scattered by k/10 times the shortest arc (k the
//                    second argument), so that the degeneracy loop takes several rounds: each round
//                    re-solves only the axes given new separations, then checks validity
//   CheckValidity    check_validity() of a valid embedding
//   EmbeddingComb    embed() of an exact comb of 25, 62, 250 teeth (4 patches a tooth) whose
//                    teeth and gaps are 1-2e-3 of the bar: /0 with the default feature
//                    minimums (one round, nothing to separate), /1 with the old absolute
//                    minimum (min_length_floor = min_length: every tooth grows to min_length,
//                    and the rounds and separations of the degeneracy loop show its cost)
#include "polycube/embedding.h"
#include "polycube/polycube.h"
#include "polycube/random_polycube.h"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

namespace polycube {
namespace {

// The 45 x 45 grid has arcs far below 1% of the diagonal; a user would lower the minimum.
constexpr double kMinLength = 1e-4;

struct Case {
  RandomPolycube mesh;
  LayoutGraph graph;
  Coloring coloring;
  Embedding exact;
  Eigen::VectorXd perturbed;  // exact offsets + noise of half the shortest arc
};

// The exact offsets plus noise of `times` the shortest arc.
Eigen::VectorXd scattered(const Case& c, double times) {
  const double shortest = c.exact.space.arc_lengths(c.graph, c.exact.offsets).cwiseAbs().minCoeff();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, times * shortest);
  Eigen::VectorXd out = c.exact.offsets;
  for (Eigen::Index p = 0; p < out.size(); ++p) out[p] += noise(rng);
  return out;
}

// pillars -> patches: 5 per pillar plus the plate's 6.
const Case& pillar_grid(int pillars) {
  static std::map<int, std::unique_ptr<Case>> cache;
  auto& slot = cache[pillars];
  if (slot) return *slot;
  slot = std::make_unique<Case>();
  Case& c = *slot;
  RandomPolycubeOptions o;
  o.seed = 1;
  o.pillars = pillars;
  o.target_triangles = 2000 + 60 * pillars * pillars;
  c.mesh = random_polycube(o);
  c.graph = build_layout_graph(c.mesh.V, c.mesh.F, c.mesh.seams).graph;
  c.coloring = color_arcs(c.graph, c.mesh.V, c.mesh.F).coloring;
  EmbeddingOptions eo;
  eo.min_length = kMinLength;
  c.exact = embed(c.graph, c.coloring, c.mesh.V, c.mesh.F, eo).embedding;
  c.perturbed = scattered(c, 0.5);
  return c;
}

void counters(benchmark::State& state, const Case& c) {
  state.counters["patches"] = c.graph.num_patches();
  state.counters["arcs"] = c.graph.num_arcs();
}

// The timed embed() loop, with the mean time in the three QPs (qp_ms); the last result.
EmbeddingResult timed_embed(benchmark::State& state, const Case& c, const EmbeddingOptions& o) {
  double qp_ms = 0;
  EmbeddingResult last;
  for (auto _ : state) {
    last = embed(c.graph, c.coloring, c.mesh.V, c.mesh.F, o);
    benchmark::DoNotOptimize(last.embedding.offsets.data());
    qp_ms += last.embedding.qp_ms;
  }
  state.counters["qp_ms"] = qp_ms / double(state.iterations());
  counters(state, c);
  return last;
}

void BM_EmbeddingQP(benchmark::State& state) {
  const Case& c = pillar_grid(int(state.range(0)));
  EmbeddingOptions o;
  o.min_length = kMinLength;
  o.target_offsets = c.perturbed;
  o.frame = c.exact.frame;
  o.permutation = c.exact.permutation;
  o.max_rounds = 1;
  timed_embed(state, c, o);
}

void BM_EmbeddingFit(benchmark::State& state) {
  const Case& c = pillar_grid(int(state.range(0)));
  EmbeddingOptions o;
  o.min_length = kMinLength;
  timed_embed(state, c, o);
  state.counters["triangles"] = double(c.mesh.F.rows());
}

// timed_embed, which must go through, with the rounds and the separations of the last run.
void embed_and_count(benchmark::State& state, const Case& c, const EmbeddingOptions& o,
                     const char* failure) {
  const EmbeddingResult last = timed_embed(state, c, o);
  if (!last.report.ok()) state.SkipWithError(failure);
  state.counters["rounds"] = last.embedding.rounds;
  state.counters["separations"] = double(last.embedding.separations_added.size());
}

void BM_EmbeddingRounds(benchmark::State& state) {
  const Case& c = pillar_grid(int(state.range(0)));
  EmbeddingOptions o;
  o.min_length = kMinLength;
  o.target_offsets = scattered(c, 0.1 * double(state.range(1)));
  o.frame = c.exact.frame;
  o.permutation = c.exact.permutation;
  embed_and_count(state, c, o, "scattered targets did not embed");
}

void BM_CheckValidity(benchmark::State& state) {
  const Case& c = pillar_grid(int(state.range(0)));
  for (auto _ : state) {
    Validity v = check_validity(c.graph, c.exact.space, c.exact.offsets, {kMinLength});
    benchmark::DoNotOptimize(v.valid);
  }
  counters(state, c);
}

void BM_EmbeddingComb(benchmark::State& state) {
  static std::map<int, std::unique_ptr<Case>> cache;
  auto& slot = cache[int(state.range(0))];
  if (!slot) {
    slot = std::make_unique<Case>();
    RandomPolycubeOptions o;
    o.teeth = int(state.range(0));
    o.tooth = 1e-3;
    o.target_triangles = 2000 + 40 * o.teeth;
    slot->mesh = random_polycube(o);
    slot->graph = build_layout_graph(slot->mesh.V, slot->mesh.F, slot->mesh.seams).graph;
    slot->coloring = color_arcs(slot->graph, slot->mesh.V, slot->mesh.F).coloring;
  }
  const Case& c = *slot;
  EmbeddingOptions o;
  if (state.range(1)) o.min_length_floor = o.min_length;
  embed_and_count(state, c, o, "comb did not embed");
}

// 1, 4, 14, 45 pillars: 11, 86, 986, 10131 patches.
BENCHMARK(BM_EmbeddingQP)->Arg(1)->Arg(4)->Arg(14)->Arg(45)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbeddingFit)->Arg(1)->Arg(4)->Arg(14)->Arg(45)->Unit(benchmark::kMillisecond);
// 26 patches scattered by 3 shortest arcs (4 rounds), 986 by half of one (2 rounds) and by one
// (4 rounds, 1,754 separations: the separation loop's candidates by the thousand); 51 and 86
// patches by 10 (where the plain rounds fail: contact repairs give way to nesting).
BENCHMARK(BM_EmbeddingRounds)
    ->Args({2, 30})
    ->Args({14, 5})
    ->Args({14, 10})
    ->Args({3, 100})
    ->Args({4, 100})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckValidity)->Arg(1)->Arg(4)->Arg(14)->Arg(45)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbeddingComb)->ArgsProduct({{25, 62, 250}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace polycube
