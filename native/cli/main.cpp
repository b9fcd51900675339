// polycube graph|solve|param|quads|hex|propose MESH.obj [--seams EDGES.txt] [-o OUT] [--json STATS.json]
// Exit 0 on success, 2 on invalid input (errors in the JSON and on stderr), 1 on I/O failure,
// 3 on an internal error, 130 when interrupted (docs/errors.md).
#include "polycube/hex_io.h"
#include "polycube/obj_io.h"
#include "polycube/proposal.h"
#include "polycube/parameterization.h"
#include "polycube/quad_mesh.h"
#include "polycube/solve.h"

#include "polycube/stats.h"

#include "batch.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <unistd.h>

using namespace polycube;

namespace {

const char* kUsage =
    "usage: polycube graph|solve|param|quads|hex|propose MESH.obj [--seams EDGES.txt] [-o OUT.obj] [--json STATS.json]\n"
    "  graph  validate the seam graph and print its counts\n"
    "  solve  also fit the optimal polycube; -o writes it (input frame, arcs as 'l')\n"
    "  param  also map the mesh bijectively onto it; -o writes the polycube mesh (input frame,\n"
    "         input vertices first, split midpoints appended), the JSON its quality figures\n"
    "  quads  quad mesh through the integer polycube (OpenSubdiv); -o writes the quads (input\n"
    "         frame) as OUT.obj, OUT.mesh (MEDIT) or OUT.vtk (with each quad's scaled_jacobian and\n"
    "         surface_jacobian), the JSON its figures; --size H (cell, fraction of the diagonal) or --faces N,\n"
    "         --level L (default 1), --scheme bilinear|catmark, --untangle on|off (default on:\n"
    "         vertices slide on the surface where quads fold), --creases DEG (default 0, off;\n"
    "         45 for CAD parts: quad edges move onto the input's sharp edges inside faces,\n"
    "         dihedral above DEG, that no seam follows)\n"
    "  hex    all-hex mesh through the integer polycube (boundary: its coarse quads; interior:\n"
    "         harmonic, untangled, smoothed); -o writes HEX.mesh (MEDIT) or HEX.vtk (with each\n"
    "         hex's scaled_jacobian), the JSON its figures; --size H or --cells N (surface cells),\n"
    "         --padding on|off (default on)\n"
    "  quads and hex warn on stderr when cells with a corner Jacobian <= 0 remain, when quads\n"
    "         (the hexes' boundary quads) fold against the input triangle under a corner, and\n"
    "         when cells are crushed (shortest edge under 1 % of the median cell's)\n"
    "  MESH is an OBJ (seams as 'l' elements) or an OFF file (no seams)\n"
    "  propose  propose seams (automatic layout); -o writes the mesh with them as 'l' elements;\n"
    "           seams already in the input are kept (locked)\n"
    "  seams come from the OBJ's 'l' elements or from EDGES.txt (0-based 'i j' per line)\n"
    "  --propose (any command): propose seams first when the mesh has none; --detail 0..1,\n"
    "           --attempts N (settings tried until the layout embeds and maps, default 21;\n"
    "           past the 9th only when none went through and one was valid)\n"
    "  --fill-handles (any command, a mesh without seams): first cut the handles within balls\n"
    "           below --handle-area A of the surface area (default 0.002: too small for a polycube\n"
    "           tunnel) and cap them; the JSON's filled_handles counts them, and -o of propose\n"
    "           writes the filled mesh. When a proposal does not go through, its JSON names the\n"
    "           handles that may be why (small_handles: triangles of each) and the A that fills\n"
    "           them (fill_area)\n"
    "  solve options: --energy planes|nodes  --min-length EPS (fraction of the diagonal)\n"
    "                 --length-floor F (each arc keeps F of its mesh length, default 0.3; 0: off)\n"
    "  batch INPUTS... --out DIR: many meshes on Dask (polycube batch --help)\n"
    "  -o and --json never overwrite an input unless --force; files are written whole or not at all\n"
    "  exit 0 ok, 2 invalid input, 1 unreadable or unwritable file, 3 internal error, 130 interrupted\n";

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

struct Args {
  std::string command, mesh, seams, out, json;
  SolveOptions options;
  bool propose = false;
  bool fill_handles = false;
  bool force = false;  // -o / --json may overwrite an input
  FillHandlesOptions fill;
  int filled_handles = -1;  // set once filled
  ProposalOptions proposal;
  QuadMeshOptions quads;
  HexMeshOptions hex;
};

// Option values are read whole: "--faces 1e9" is no integer (std::stoi read it as 1), and
// "nan" no number of this range.
double number(const std::string& key, const std::string& text, double lo, double hi) {
  size_t used = 0;
  double x = std::nan("");
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || !(x >= lo && x <= hi))
    throw std::invalid_argument(key + " needs a number in [" + fmt(lo) + ", " + fmt(hi) + "], not '" + text + "'");
  return x;
}

int integer(const std::string& key, const std::string& text, long long lo, long long hi) {
  size_t used = 0;
  long long i = lo - 1;
  try {
    i = std::stoll(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || i < lo || i > hi)
    throw std::invalid_argument(key + " needs a whole number in " + std::to_string(lo) + ".." +
                                std::to_string(hi) + ", not '" + text + "'");
  return int(i);
}

// One of `choices` (as "a|b"), or std::invalid_argument naming the option and the value.
std::string choice(const std::string& key, const std::string& text, const std::string& choices) {
  if (("|" + choices + "|").find("|" + text + "|") == std::string::npos || text.empty())
    throw std::invalid_argument(key + " needs " + choices + ", not '" + text + "'");
  return text;
}

// False without a command and a mesh (the usage is printed); std::invalid_argument naming the
// culprit for anything else malformed: an unknown command or option, a missing or bad value.
bool parse(int argc, char** argv, Args& a) {
  if (argc < 3) return false;
  a.command = argv[1];
  a.mesh = argv[2];
  choice("the command", a.command, "graph|solve|param|quads|hex|propose");
  for (int i = 3; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--propose" || k == "--fill-handles" || k == "--force") {
      (k == "--propose" ? a.propose : k == "--force" ? a.force : a.fill_handles) = true;
      continue;
    }
    const auto value = [&] {
      if (i + 1 >= argc) throw std::invalid_argument(k + " needs a value");
      return std::string(argv[++i]);
    };
    const auto file = [&] {
      const std::string v = value();
      if (v.empty()) throw std::invalid_argument(k + " needs a file name");
      return v;
    };
    if (k == "--seams") a.seams = file();
    else if (k == "-o") a.out = file();
    else if (k == "--json") a.json = file();
    else if (k == "--detail") a.proposal.detail = number(k, value(), 0, 1);
    else if (k == "--attempts") a.proposal.attempts.max_attempts = integer(k, value(), 1, 1000);
    else if (k == "--handle-area") a.fill.max_area = number(k, value(), 1e-12, 1);
    else if (k == "--size") a.quads.grid.size = a.hex.grid.size = number(k, value(), 1e-6, 1);
    else if (k == "--cells") a.hex.grid.cells = integer(k, value(), 1, std::numeric_limits<int>::max());
    else if (k == "--padding") a.hex.layout.padding = choice(k, value(), "on|off") == "on";
    else if (k == "--faces") a.quads.faces = integer(k, value(), 1, std::numeric_limits<int>::max());
    else if (k == "--level") a.quads.refine.level = integer(k, value(), 0, 8);
    else if (k == "--untangle") a.quads.untangle.enabled = choice(k, value(), "on|off") == "on";
    else if (k == "--creases") a.quads.untangle.crease_angle = number(k, value(), 0, 179);
    else if (k == "--scheme")
      a.quads.refine.scheme = choice(k, value(), "bilinear|catmark") == "catmark" ? RefineOptions::Scheme::CatmullClark
                                                                                : RefineOptions::Scheme::Bilinear;
    else if (k == "--min-length") a.options.embedding.min_length = number(k, value(), 1e-12, 1);
    else if (k == "--length-floor") a.options.embedding.length_floor = number(k, value(), 0, 1);
    else if (k == "--energy")
      a.options.embedding.energy = choice(k, value(), "planes|nodes") == "nodes"
                                       ? EmbeddingOptions::Energy::NodePositions
                                       : EmbeddingOptions::Energy::PatchPlanes;
    else throw std::invalid_argument("unknown option '" + k + "' (polycube with no arguments lists them)");
  }
  return true;
}

// Polygons of the polycube in the mesh's frame, arcs as `l` elements.
void write_polycube(const std::string& path, const Solution& s) {
  std::vector<std::vector<int>> polys;
  for (const PolycubeFace& f : s.polycube.faces) polys.insert(polys.end(), f.polygons.begin(), f.polygons.end());
  RowMatrixX2i lines(s.graph.num_arcs(), 2);
  for (int a = 0; a < s.graph.num_arcs(); ++a) lines.row(a) << s.graph.arcs[a].u, s.graph.arcs[a].v;
  write_obj(path, s.embedding.frame.to_world(s.polycube.nodes), polys, lines);
}

volatile std::sig_atomic_t interrupted = 0;

// A progress bar on stderr when it is a terminal, nothing otherwise: the stage and the fraction
// of it done, redrawn in place by the long stages' reports (on the main thread, also from inside
// their loops) and cleared before anything else is printed. Each report is also where Ctrl-C
// stops the run.
class StatusBar {
 public:
  void stage(const char* name) { name_ = name; }
  bool report(int done, int total) {
    if (on_ && total > 0) {
      constexpr int kWidth = 30;
      const int filled = std::clamp(done * kWidth / total, 0, kWidth);
      std::fprintf(stderr, "\r\033[K%s [%s%s] %d/%d %c", name_, std::string(filled, '#').c_str(),
                   std::string(kWidth - filled, '.').c_str(), done, total, "|/-\\"[turn_++ % 4]);
      std::fflush(stderr);
      drawn_ = true;
    }
    return !interrupted;
  }
  void clear() {
    if (drawn_) std::fputs("\r\033[K", stderr), std::fflush(stderr);
    drawn_ = false;
  }

 private:
  const bool on_ = isatty(STDERR_FILENO);
  const char* name_ = "";
  bool drawn_ = false;
  unsigned turn_ = 0;
};

StatusBar bar;

// The mesh is written all the same (exit 0): say so rather than let a folded cell pass unseen.
void warn_inverted(const char* what, int inverted, double min_scaled_jacobian) {
  if (inverted > 0)
    std::cerr << "polycube: warning: " << inverted << " " << what
              << " with a corner Jacobian <= 0 remain (min scaled Jacobian " << min_scaled_jacobian << ")\n";
}

// The same for quads bent over the input (QuadQuality::folded), which Verdict's measure misses.
void warn_folded(const char* what, int folded) {
  if (folded > 0)
    std::cerr << "polycube: warning: " << folded << " " << what
              << " fold against the input (a corner Jacobian <= 0 against the input triangle under it)\n";
}

// The same for cells crushed flat (QuadQuality/HexQuality::crushed), which no Jacobian sees.
void warn_crushed(const char* what, int crushed) {
  if (crushed > 0)
    std::cerr << "polycube: warning: " << crushed << " " << what
              << " are crushed (shortest edge under 1 % of the median one's)\n";
}

// JSON text whatever bytes the messages carry (a path that is no UTF-8): replaced, not thrown.
std::string dump(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace); }

int finish(const Args& a, Json j, const Report& report, double total_ms) {
  bar.clear();
  if (j.value("reoriented", false))
    std::cerr << "warning: the triangles all faced inward; they were reversed (the input file is unchanged)\n";
  if (j.value("unreferenced_vertices", 0) > 0)
    std::cerr << "warning: " << j["unreferenced_vertices"] << " vertex(es) in no triangle were ignored\n";
  j["errors"] = errors_json(report);
  j["errors_omitted"] = report.omitted;
  if (a.filled_handles >= 0) j["filled_handles"] = a.filled_handles;
  j["time_ms"]["total"] = total_ms;
  for (const Error& e : report.errors) std::cerr << "error [" << error_code_name(e.code) << "] " << e.message << "\n";
  if (report.omitted) std::cerr << "... and " << report.omitted << " more\n";
  if (!a.json.empty()) {
    try {
      write_atomically(a.json, [&](const std::string& temp) {
        std::ofstream out(temp);
        out << dump(j) << "\n";
        if (!out.flush()) throw std::runtime_error(temp + ": cannot write");
      });
    } catch (const std::exception& ex) {
      return std::cerr << "polycube: " << ex.what() << "\n", 1;
    }
  } else if (report.ok()) {
    std::cout << dump(j) << "\n";
  }
  return report.ok() ? 0 : 2;
}

// An output that is one of the inputs (also through a link) would be overwritten by the run:
// refused before anything is read, unless --force. Two outputs that are one file, always.
std::string clobbered(const Args& a) {
  const std::pair<const std::string*, const char*> outs[] = {{&a.out, "-o"}, {&a.json, "--json"}};
  const std::string* ins[] = {&a.mesh, &a.seams, &a.out};
  for (const auto& [out, flag] : outs)
    for (const std::string* in : ins) {
      if (out->empty() || in->empty() || in == out || (a.force && in != &a.out)) continue;
      std::error_code ec;
      if (*in == *out || std::filesystem::equivalent(*in, *out, ec))
        return std::string(flag) + " " + *out + " would overwrite " + *in + "; choose another output" +
               (in == &a.out ? "" : " (or --force)");
    }
  return "";
}

// OUT.mesh and OUT.vtk by write_quad_mesh (the .vtk with each quad's figures), else OBJ.
void write_quads(const std::string& path, const QuadMeshResult& r) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".mesh" || ext == ".vtk")
    return write_atomically(path, [&](const std::string& temp) { write_quad_mesh(temp, r.mesh.V, r.mesh.Q, r.quality); });
  std::vector<std::vector<int>> quads(r.mesh.Q.rows());
  for (int q = 0; q < r.mesh.Q.rows(); ++q) quads[q] = {r.mesh.Q(q, 0), r.mesh.Q(q, 1), r.mesh.Q(q, 2), r.mesh.Q(q, 3)};
  write_obj(path, r.mesh.V, quads, RowMatrixX2i());
}

// write(), its failure (a file that cannot be written) as exit 1 and its message.
template <class Write>
bool written(Write&& write) {
  try {
    write();
    return true;
  } catch (const std::runtime_error& ex) {
    bar.clear();
    std::cerr << "polycube: " << ex.what() << "\n";
    return false;
  }
}

int run(int argc, char** argv) {
  Args a;
  try {
    if (!parse(argc, argv, a)) return std::cerr << kUsage, 2;
  } catch (const std::invalid_argument& ex) {
    return std::cerr << "polycube: " << ex.what() << "\n", 2;
  }
  if (const std::string why = clobbered(a); !why.empty()) return std::cerr << "polycube: " << why << "\n", 1;
  // Ctrl-C stops the long stages at their next report (Cancelled, caught in main).
  const Progress progress = [](int done, int total) { return bar.report(done, total); };
  a.proposal.attempts.progress = a.quads.progress = a.hex.progress = progress;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); };
  ObjMesh mesh;
  try {
    mesh = read_mesh(a.mesh);
    if (!a.seams.empty()) mesh.lines = read_edge_pairs(a.seams);
  } catch (const std::exception& ex) {
    std::cerr << "polycube: " << ex.what() << "\n";
    return 1;
  }
  if (!mesh.report.ok()) return finish(a, Json::object(), mesh.report, elapsed());
  if (a.fill_handles) {
    if (mesh.lines.rows() > 0) {
      Report r;
      r.add({ErrorCode::InvalidArgument, "--fill-handles needs a mesh without seams (it renumbers vertices)", {}, {}, {}, {}, {}});
      return finish(a, Json::object(), r, elapsed());
    }
    FilledMesh m = fill_small_handles(mesh.V, mesh.F, a.fill);
    if (!m.report.ok()) return finish(a, Json::object(), m.report, elapsed());
    mesh.V = std::move(m.V), mesh.F = std::move(m.F);
    a.filled_handles = m.filled;
  }
  if (a.command == "propose" || (a.propose && mesh.lines.rows() == 0)) {
    a.proposal.locked_seams = mesh.lines;
    bar.stage("propose");
    const Proposal p = propose_layout(mesh.V, mesh.F, a.proposal);
    if (a.command == "propose") {
      Json j = {{"charts", p.charts}, {"corners", p.corners}, {"seams", p.seams.rows()},
                {"valid", p.valid}, {"embeds", p.embeds}, {"maps", p.maps},
                {"attempts", p.attempts}, {"detail", p.detail}, {"repairs", p.repairs},
                {"reoriented", p.reoriented}};
      for (const auto& [step, ms] : p.time_ms) j["time_ms"][step] = ms;
      j["small_handles"] = Json::array();
      for (const std::vector<int>& faces : p.small_handles) j["small_handles"].push_back(int(faces.size()));
      j["fill_area"] = p.fill_area;
      j["attempt_log"] = Json::array();
      for (const ProposalAttempt& t : p.attempt_log) {
        Json r = Json::array();
        for (int i = 0; i < 3; ++i) r.push_back({t.rotation(i, 0), t.rotation(i, 1), t.rotation(i, 2)});
        j["attempt_log"].push_back({{"detail", t.detail}, {"rotation", r}, {"charts", t.charts},
                                    {"valid", t.valid}, {"embeds", t.embeds},
                                    {"map_checked", t.map_checked}, {"maps", t.maps},
                                    {"stretch", std::isfinite(t.stretch) ? Json(t.stretch) : Json()},
                                    {"ms", t.ms}});
      }
      if (p.valid && !a.out.empty() &&
          !written([&] { write_obj(a.out, mesh.V, outward_faces(mesh.V, mesh.F), p.seams); }))
        return 1;
      return finish(a, j, p.report, elapsed());
    }
    if (!p.valid) return finish(a, Json::object(), p.report, elapsed());
    mesh.lines = p.seams;
  }
  if (a.command == "graph") {
    LayoutGraphResult r = build_layout_graph(mesh.V, mesh.F, mesh.lines, a.options.graph);
    Json j = graph_stats(r.graph);
    if (r.report.ok()) {
      ColoringResult c = color_arcs(r.graph, mesh.V, mesh.F);
      r.report.merge(c.report);
      if (c.report.ok()) {
        ShapeSpaceResult sp = build_shape_space(r.graph, c.coloring);
        r.report.merge(sp.report);
        j["dimension"] = sp.space.dimension();
      }
    }
    return finish(a, j, r.report, elapsed());
  }
  const Solution s = solve(mesh.V, mesh.F, mesh.lines, a.options);
  Json j = solution_stats(s);
  Report report = s.report;
  if (s.ok() && !s.validity.valid) report.merge(s.validity.report);
  if (a.command == "param" && report.ok()) {
    bar.stage("param");
    ParameterizationOptions po;
    po.untangle.heartbeat = po.relax.heartbeat = Heartbeat(progress, 0, 1);
    const ParameterizationResult r = parameterize(s, po);
    j["parameterization"] = parameterization_stats(r);
    report.merge(r.report);
    if (r.report.ok() && !a.out.empty() &&
        !written([&] { write_obj(a.out, s.embedding.frame.to_world(r.param.V), r.param.F, r.param.uv); }))
      return 1;
    return finish(a, j, report, elapsed());
  }
  if (a.command == "quads" && report.ok()) {
    bar.stage("quads");
    const QuadMeshResult r = quad_mesh(s, a.quads);
    j["quads"] = quad_mesh_stats(r);
    report.merge(r.report);
    bar.clear();
    if (r.report.ok()) warn_inverted("quads", r.quality.inverted, r.quality.min_scaled_jacobian);
    if (r.report.ok()) warn_folded("quads", r.quality.folded);
    if (r.report.ok()) warn_crushed("quads", r.quality.crushed);
    if (r.report.ok() && !a.out.empty() && !written([&] { write_quads(a.out, r); })) return 1;
    return finish(a, j, report, elapsed());
  }
  if (a.command == "hex" && report.ok()) {
    bar.stage("hex");
    const HexMeshResult r = hex_mesh(s, a.hex);
    j["hex"] = hex_mesh_stats(r);
    report.merge(r.report);
    bar.clear();
    if (r.report.ok()) warn_inverted("hexes", r.quality.inverted, r.quality.min_scaled_jacobian);
    if (r.report.ok()) warn_folded("boundary quads", r.quality.boundary_folded);
    if (r.report.ok()) warn_crushed("hexes", r.quality.crushed);
    if (r.report.ok() && !a.out.empty() &&
        !written([&] { write_atomically(a.out, [&](const std::string& temp) { write_hex_mesh(temp, r.mesh.V, r.mesh.H); }); }))
      return 1;
    return finish(a, j, report, elapsed());
  }
  if (s.ok() && !a.out.empty() && !written([&] { write_polycube(a.out, s); })) return 1;
  return finish(a, j, report, elapsed());
}

}  // namespace

int main(int argc, char** argv) {
  // `polycube batch` is the Python batch runner (batch.cpp), not a command of this file.
  if (argc >= 2 && std::string(argv[1]) == "batch") return exec_batch(argc, argv);
  std::signal(SIGINT, [](int) { interrupted = 1; });
  try {
    return run(argc, argv);
  } catch (const Cancelled&) {
    bar.clear();
    std::cerr << "polycube: interrupted\n";
    return 130;
  } catch (const std::bad_alloc&) {
    bar.clear();
    std::cerr << "polycube: out of memory\n";
    return 1;
  } catch (const std::exception& ex) {  // a broken invariant: a bug, with its file and line
    bar.clear();
    std::cerr << "polycube: internal error: " << ex.what() << "\n";
    return 3;
  }
}
