// Embedding feedback of the repair (Repairer, see repairer.h): once the layout is valid,
// solve() checks that it embeds; the smallest chart named by its errors grows or merges and the
// topology rounds run again:
//   infeasible_signs   the arcs' sign constraints contradict around a cycle
//   polycube_defect    faces touch or cross, or an arc has zero length, after separation
// (the first rounds grow the chart by a ring instead, keeping the charts)
//   restore_chart      once it embeds, a chart of the graph-cut labeling that the repairs took
//                      away comes back if the layout stays valid and still embeds
#include "proposal/repairer.h"

#include "polycube/solve.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace polycube::proposal {

namespace {

constexpr int kRestoreTries = 40;  // charts restore_charts tries to give back
constexpr int kGrowRounds = 10;  // embedding rounds that grow a chart before merging one
constexpr double kGrowMaxArea = 0.05;  // charts above this fraction of the area never grow

}  // namespace

bool Repairer::grow_chart(int c) {
  if (charts.area[c] > kGrowMaxArea) return false;
  std::vector<char> rim(ctx.topo.num_vertices, 0);
  for (int f : charts.faces[c])
    for (int k = 0; k < 3; ++k) rim[(*ctx.F)(f, k)] = 1;
  std::vector<int> grown;
  for (int f = 0; f < ctx.num_faces(); ++f) {
    const int d = charts.face_chart[f];
    if (d != c && !chart_has_cut[d] &&
        (rim[(*ctx.F)(f, 0)] || rim[(*ctx.F)(f, 1)] || rim[(*ctx.F)(f, 2)]))
      grown.push_back(f);
  }
  relabel(grown, charts.label[c]);
  return !grown.empty();
}

bool Repairer::fix_embedding(const Report& report, const LayoutGraph& g) {
  std::set<int> named;
  for (const Error& e : report.errors)
    for (int c : charts_of(e, g)) named.insert(c);
  std::vector<int> cs(named.begin(), named.end());
  if (cs.empty()) return false;
  std::sort(cs.begin(), cs.end(), [&](int a, int b) { return charts.area[a] < charts.area[b]; });
  const bool grow_first = embed_rounds <= kGrowRounds;
  const auto merge_any = [&] {
    return std::any_of(cs.begin(), cs.end(), [&](int c) { return merge_chart(c, false); });
  };
  if (grow_first ? !grow_chart(cs[0]) && !merge_any() : !merge_any() && !grow_chart(cs[0]))
    return false;
  fire(report.errors[0].code == ErrorCode::InfeasibleConstraints ? "infeasible_signs"
                                                                 : "polycube_defect");
  return true;
}

void Repairer::restore_charts(const Labels& initial) {
  const Charts before = find_charts(ctx, initial);
  std::vector<std::pair<double, int>> order;  // (data cost the chart's label saves, chart)
  for (int c = 0; c < before.count(); ++c) {
    if (before.area[c] < params.min_chart_area) continue;
    double gain = 0;
    for (int f : before.faces[c]) gain += ctx.data(f, labels[f]) - ctx.data(f, before.label[c]);
    if (gain > 0) order.emplace_back(gain, c);
  }
  std::sort(order.rbegin(), order.rend());
  if (order.size() > size_t(kRestoreTries)) order.resize(kRestoreTries);
  for (auto [gain, c] : order) {
    if (cancelled()) return;
    Labels kept = labels;
    relabel(before.faces[c], before.label[c]);
    if (validate_seams(ctx, chart_seams(ctx, labels), params.graph).ok() &&
        embedding_problems(ctx, labels).ok())
      fire("restore_chart");
    else
      labels.swap(kept);
  }
}

Report embedding_problems(const Context& ctx, const std::vector<int>& labels,
                          LayoutGraph* graph) {
  Solution s = solve(*ctx.V, *ctx.F, chart_seams(ctx, labels));
  Report out = s.ok() ? s.validity.report : s.report;
  if (graph) *graph = std::move(s.graph);
  return out;
}

}  // namespace polycube::proposal
