#include "app/view.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "app/cli_common.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"

#ifdef FLEXFRAME_HAVE_VIEWER
namespace flexframe {
/// The viewer page with three.js inlined (cmake/make-viewer-page.cmake), as chunks ending in
/// nullptr (cmake/embed-text.cmake).
extern const char* const kViewerPage[];
}  // namespace flexframe
#endif

namespace flexframe::cli {

std::vector<BeamSample> beam_samples(const std::vector<BeamNode>& nodes, const Vec3d& y_axis,
                                     double scale, int per_element) {
  std::vector<BeamSample> out;
  if (nodes.size() < 2) return out;
  per_element = std::max(per_element, 1);
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    const BeamNode &a = nodes[k], &b = nodes[k + 1];
    const Vec3d pa = a.r - a.u, pb = b.r - b.u;  // undeformed
    const Vec3d chord = pb - pa;
    const double le = chord.norm();
    const Vec3d e = le > 0.0 ? Vec3d(chord / le) : Vec3d(1, 0, 0);
    // axial parts, transverse parts and slopes (θ × e), magnified
    const double ax_a = scale * a.u.dot(e), ax_b = scale * b.u.dot(e);
    const Vec3d w_a = scale * a.u - ax_a * e, w_b = scale * b.u - ax_b * e;
    const Vec3d g_a = scale * le * a.theta.cross(e), g_b = scale * le * b.theta.cross(e);
    const double tw_a = scale * a.theta.dot(e), tw_b = scale * b.theta.dot(e);
    Vec3d y0 = y_axis - y_axis.dot(e) * e;
    y0 = y0.norm() > 1e-12 ? Vec3d(y0.normalized()) : Vec3d(e.unitOrthogonal());
    for (int j = k == 0 ? 0 : 1; j <= per_element; ++j) {
      const double s = static_cast<double>(j) / per_element, s2 = s * s, s3 = s2 * s;
      const double h1 = 1 - 3 * s2 + 2 * s3, h2 = s - 2 * s2 + s3, h3 = 3 * s2 - 2 * s3,
                   h4 = s3 - s2;
      const double d1 = -6 * s + 6 * s2, d2 = 1 - 4 * s + 3 * s2, d3 = 6 * s - 6 * s2,
                   d4 = 3 * s2 - 2 * s;
      const Vec3d d = ((1 - s) * ax_a + s * ax_b) * e + h1 * w_a + h2 * g_a + h3 * w_b + h4 * g_b;
      const Vec3d dd = (ax_b - ax_a) * e + d1 * w_a + d2 * g_a + d3 * w_b + d4 * g_b;  // per ξ
      BeamSample p;
      p.p = pa + s * chord + d;
      Vec3d t = chord + dd;
      t = t.norm() > 0.0 ? Vec3d(t.normalized()) : e;
      const double phi = (1 - s) * tw_a + s * tw_b;
      const Vec3d y1 = std::cos(phi) * y0 + std::sin(phi) * e.cross(y0);
      Vec3d ey = y1 - y1.dot(t) * t;
      ey = ey.norm() > 1e-12 ? Vec3d(ey.normalized()) : Vec3d(t.unitOrthogonal());
      p.ey = ey;
      p.ez = t.cross(ey);
      out.push_back(p);
    }
  }
  return out;
}

namespace {

/// A column of the results by name, or null.
const std::vector<double>* column(const ResultTable& t, const std::string& name) {
  const int k = t.find(name);
  return k < 0 ? nullptr : &t.columns[static_cast<std::size_t>(k)];
}

/// Three columns name[1..3].
struct Vec3Columns {
  const std::vector<double>* c[3] = {nullptr, nullptr, nullptr};
  bool ok() const { return c[0] && c[1] && c[2]; }
  Vec3d at(std::size_t i) const { return {(*c[0])[i], (*c[1])[i], (*c[2])[i]}; }
};

Vec3Columns vec_columns(const ResultTable& t, const std::string& name) {
  Vec3Columns v;
  for (int i = 0; i < 3; ++i) v.c[i] = column(t, name + "[" + std::to_string(i + 1) + "]");
  return v;
}

/// A frame's columns: r_0 and R.T (rows: the frame's axes in world).
struct FrameColumns {
  std::string name;
  Vec3Columns r;
  Vec3Columns rows[3];
  bool ok() const { return r.ok() && rows[0].ok() && rows[1].ok() && rows[2].ok(); }
};

FrameColumns frame_columns(const ResultTable& t, const std::string& name) {
  FrameColumns f;
  f.name = name;
  f.r = vec_columns(t, name + ".r_0");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      f.rows[i].c[j] =
          column(t, name + ".R.T[" + std::to_string(i + 1) + "," + std::to_string(j + 1) + "]");
  return f;
}

struct BeamColumns {
  std::string name;  // "beam" or "beam.segment[2]"
  std::string base;  // the component, "beam"
  int segment = 1;
  std::vector<Vec3Columns> r, u, theta;
  FrameColumns frame;  // its tangent frame: frame_a, or the joint before the segment
  const std::vector<double>*height = nullptr, *width = nullptr;
};

struct BodyColumns {
  std::string name;
  Vec3Columns cm, frame_a;
  const std::vector<double>* mass = nullptr;
};

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

/// JSON text of a string, with '<' escaped so that the page's script cannot be ended early.
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '<') {
      out += "\\u003c";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// Numbers to 6 significant digits (a page of many frames stays small), comma-separated.
class Numbers {
 public:
  explicit Numbers(std::string& out) : out_(out) {}
  void operator()(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v == 0.0 ? 0.0 : v);  // no "-0"
    if (!first_) out_ += ',';
    out_ += buf;
    first_ = false;
  }
  void operator()(const Vec3d& v) {
    for (int i = 0; i < 3; ++i) (*this)(v(i));
  }

 private:
  std::string& out_;
  bool first_ = true;
};

struct Scene {
  std::vector<std::size_t> rows;  // the result rows shown
  std::vector<double> times;
  struct Beam {
    std::string name;
    double height = 0.0, width = 0.0;
    int samples = 0;
    std::vector<std::vector<BeamSample>> frames;  // per row shown
  };
  struct Body {
    std::string name;
    double mass = 0.0, radius = 0.0;
    std::vector<Vec3d> cm, frame_a;
  };
  struct Axes {
    std::string name;
    std::vector<Vec3d> p;
    std::vector<Mat3d> rows;  // R.T per row shown
  };
  std::vector<Beam> beams;
  std::vector<Body> bodies;
  std::vector<Axes> frames;
  Vec3d lo = Vec3d::Constant(HUGE_VAL), hi = Vec3d::Constant(-HUGE_VAL);
  void take(const Vec3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

/// Samples per element: up to 8, and at most about 400 along a beam.
int per_element(std::size_t nodes) {
  return std::clamp(static_cast<int>(400 / std::max<std::size_t>(nodes - 1, 1)), 1, 8);
}

/// x ↦ A·x + b.
struct Affine {
  Mat3d A = Mat3d::Identity();
  Vec3d b = Vec3d::Zero();
  Vec3d operator()(const Vec3d& x) const { return A * x + b; }
  /// this ∘ m: m first.
  Affine then(const Affine& m) const { return {A * m.A, A * m.b + b}; }
  /// For a rotation A.
  Affine inverse() const { return {A.transpose(), -(A.transpose() * b)}; }
};

/// The rotation by the rotation vector v (Rodrigues).
Mat3d rotation(const Vec3d& v) {
  const double angle = v.norm();
  if (angle < 1e-300) return Mat3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

/// Which components meet at which of the model's nodes (frames with the same trajectory).
struct Connections {
  std::vector<std::string> components;                  // rigid ones first, then beams
  std::map<std::string, std::vector<int>> ends;         // component -> its frames (into all_frames)
  std::vector<std::string> frame_component, frame_end;  // per frame: "body", "frame_a"
  std::vector<std::vector<int>> node;                   // per node: its frames
  std::vector<int> frame_node;
  std::map<std::string, std::vector<std::size_t>> segments;  // beam -> its segments, in order
};

Connections connections(const std::vector<FrameColumns>& all_frames, const std::vector<int>& group,
                        const std::vector<BeamColumns>& beams) {
  Connections c;
  for (std::size_t i = 0; i < beams.size(); ++i) c.segments[beams[i].base].push_back(i);
  for (auto& [base, list] : c.segments)
    std::sort(list.begin(), list.end(),
              [&](std::size_t a, std::size_t b) { return beams[a].segment < beams[b].segment; });
  std::vector<std::string> rigid, flexible;
  for (std::size_t f = 0; f < all_frames.size(); ++f) {
    const std::string& n = all_frames[f].name;
    const std::size_t dot = n.rfind('.');
    const std::string comp = dot == std::string::npos ? n : n.substr(0, dot);
    c.frame_component.push_back(comp);
    c.frame_end.push_back(dot == std::string::npos ? "" : n.substr(dot + 1));
    if (!c.ends.count(comp)) (c.segments.count(comp) ? flexible : rigid).push_back(comp);
    c.ends[comp].push_back(static_cast<int>(f));
    const int g = group[f];
    if (static_cast<int>(c.node.size()) <= g) c.node.resize(static_cast<std::size_t>(g) + 1);
    c.node[static_cast<std::size_t>(g)].push_back(static_cast<int>(f));
    c.frame_node.push_back(g);
  }
  c.components = rigid;
  c.components.insert(c.components.end(), flexible.begin(), flexible.end());
  return c;
}

/// Where each part is drawn at one row: the rigid motion added to its true place.
struct Placement {
  std::map<std::string, Affine> of_component;
  std::vector<Affine> segment;  // per beam segment (index into beams)
  std::vector<Affine> frame;    // per node
  const Affine& component(const std::string& name) const {
    static const Affine identity;
    const auto it = of_component.find(name);
    return it == of_component.end() ? identity : it->second;
  }
};

Placement placement(const Connections& c, const std::vector<BeamColumns>& beams, std::size_t r,
                    double scale) {
  Placement p;
  p.segment.assign(beams.size(), Affine{});
  p.frame.assign(c.node.size(), Affine{});
  // per beam: the map its segments' magnified ends make, M_1 ∘ … ∘ M_j after segment j, where
  // M moves the segment's tip from its true pose to its magnified one
  std::map<std::string, std::vector<Affine>> prefix;
  for (const auto& [base, list] : c.segments) {
    std::vector<Affine>& pre = prefix[base];
    pre.push_back(Affine{});
    for (std::size_t i : list) {
      const BeamColumns& b = beams[i];
      const Vec3d tip = b.r.back().at(r), u = b.u.back().at(r), th = b.theta.back().at(r);
      Affine m;
      m.A = rotation((scale - 1.0) * th);
      m.b = tip + (scale - 1.0) * u - m.A * tip;
      pre.push_back(pre.back().then(m));
    }
  }
  // the transform at one end (frame) of a component placed by `whole`
  auto at_end = [&](const std::string& comp, const std::string& end, const Affine& whole) {
    const auto it = prefix.find(comp);
    if (it == prefix.end() || end == "frame_a") return whole;
    if (end == "frame_b") return whole.then(it->second.back());
    if (end.rfind("joint[", 0) == 0) {  // after segment j
      const std::size_t j = static_cast<std::size_t>(std::atoi(end.c_str() + 6));
      if (j < it->second.size()) return whole.then(it->second[j]);
    }
    return whole;
  };
  std::vector<std::pair<std::string, Affine>> queue;
  auto enter = [&](const std::string& comp, const std::string& end, const Affine& there) {
    if (p.of_component.count(comp)) return;
    Affine whole = there;
    const auto it = prefix.find(comp);
    if (it != prefix.end() && end == "frame_b") whole = there.then(it->second.back().inverse());
    p.of_component[comp] = whole;
    queue.emplace_back(comp, whole);
  };
  for (const std::string& root : c.components) {
    enter(root, "frame_a", Affine{});
    while (!queue.empty()) {
      const auto [comp, whole] = queue.back();
      queue.pop_back();
      const auto ends = c.ends.find(comp);
      if (ends == c.ends.end()) continue;
      for (int f : ends->second) {
        const Affine here = at_end(comp, c.frame_end[static_cast<std::size_t>(f)], whole);
        for (int g : c.node[static_cast<std::size_t>(c.frame_node[static_cast<std::size_t>(f)])])
          enter(c.frame_component[static_cast<std::size_t>(g)],
                c.frame_end[static_cast<std::size_t>(g)], here);
      }
    }
  }
  for (const auto& [base, list] : c.segments)
    for (std::size_t j = 0; j < list.size(); ++j)
      p.segment[list[j]] = p.component(base).then(prefix[base][j]);
  // a node is drawn where its first frame's component puts that frame
  for (std::size_t g = 0; g < c.node.size(); ++g) {
    const int f = c.node[g].front();
    p.frame[g] = at_end(c.frame_component[static_cast<std::size_t>(f)],
                        c.frame_end[static_cast<std::size_t>(f)],
                        p.component(c.frame_component[static_cast<std::size_t>(f)]));
  }
  return p;
}

/// Coordinates and sizes a page draws at most [m]: WebGL computes in single precision, and
/// beyond this a scene of metre-sized parts has no resolution left (1e308 overflows it to inf).
constexpr double kMaxCoordinate = 1e9;

Scene make_scene(const ResultTable& t, double scale, std::size_t max_frames) {
  Scene sc;
  // beams: X.node[k].r_0[1] (X = "beam" or "beam.segment[j]")
  std::map<std::string, int> beam_nodes;
  std::vector<std::string> beam_order;
  std::vector<std::string> body_names;
  std::vector<std::string> frame_names;
  for (const std::string& n : t.names) {
    const std::size_t at = n.rfind(".node[");
    if (at != std::string::npos && ends_with(n, "].r_0[1]")) {
      const std::string beam = n.substr(0, at);
      const int k = std::atoi(n.c_str() + at + 6);
      if (!beam_nodes.count(beam)) beam_order.push_back(beam);
      beam_nodes[beam] = std::max(beam_nodes[beam], k);
    } else if (ends_with(n, ".cm.r_0[1]")) {
      body_names.push_back(n.substr(0, n.size() - 10));
    } else if (ends_with(n, ".r_0[1]")) {
      frame_names.push_back(n.substr(0, n.size() - 7));
    }
  }
  std::vector<BeamColumns> beams;
  for (const std::string& name : beam_order) {
    if (beam_nodes[name] < 2) continue;  // a node alone draws nothing
    BeamColumns b;
    b.name = name;
    for (int k = 1; k <= beam_nodes[name]; ++k) {
      const std::string node = name + ".node[" + std::to_string(k) + "].";
      b.r.push_back(vec_columns(t, node + "r_0"));
      b.u.push_back(vec_columns(t, node + "u_0"));
      b.theta.push_back(vec_columns(t, node + "theta_0"));
      if (!b.r.back().ok() || !b.u.back().ok() || !b.theta.back().ok())
        throw ParameterError(t.path + ": " + node + "r_0, u_0 and theta_0 are needed to draw " +
                             name + " (record them all: --vars '" + name + ".node*')");
    }
    // the segment's tangent frame, and the beam's drawn section
    std::string base = name, frame = name + ".frame_a";
    const std::size_t seg = name.rfind(".segment[");
    if (seg != std::string::npos) {
      base = name.substr(0, seg);
      const int j = std::atoi(name.c_str() + seg + 9);
      frame = j <= 1 ? base + ".frame_a" : base + ".joint[" + std::to_string(j - 1) + "]";
    }
    b.base = base;
    b.segment = seg == std::string::npos ? 1 : std::atoi(name.c_str() + seg + 9);
    b.frame = frame_columns(t, frame);
    b.height = column(t, base + ".shape.height");
    b.width = column(t, base + ".shape.width");
    beams.push_back(std::move(b));
  }
  std::vector<BodyColumns> bodies;
  for (const std::string& name : body_names) {
    BodyColumns b{name, vec_columns(t, name + ".cm.r_0"), vec_columns(t, name + ".frame_a.r_0"),
                  column(t, name + ".m")};
    if (b.cm.ok() && b.frame_a.ok()) bodies.push_back(b);
  }
  // frames: connected frames share their potentials, so identical trajectories are one node of
  // the model; each is drawn once, and the nodes say which components meet where
  std::vector<FrameColumns> all_frames, frames;
  std::vector<int> group;  // per frame of all_frames: its node, an index into frames
  // frames are compared only within a bucket of equal first values: linear in the frames
  std::unordered_map<std::string, std::vector<int>> buckets;
  for (const std::string& name : frame_names) {
    FrameColumns f = frame_columns(t, name);
    if (!f.ok()) continue;
    std::string key;
    for (int i = 0; i < 3; ++i)
      for (const Vec3Columns* v : {&f.r, &f.rows[0], &f.rows[1]})
        key.append(reinterpret_cast<const char*>(v->c[i]->data()), sizeof(double));
    std::vector<int>& bucket = buckets[key];
    int same_as = -1;
    for (std::size_t b = 0; b < bucket.size() && same_as < 0; ++b) {
      const FrameColumns& o = frames[static_cast<std::size_t>(bucket[b])];
      bool same = true;
      for (int i = 0; i < 3 && same; ++i)
        same = *f.r.c[i] == *o.r.c[i] && *f.rows[0].c[i] == *o.rows[0].c[i] &&
               *f.rows[1].c[i] == *o.rows[1].c[i];
      if (same) same_as = bucket[b];
    }
    if (same_as < 0) bucket.push_back(static_cast<int>(frames.size()));
    if (same_as < 0) {
      same_as = static_cast<int>(frames.size());
      frames.push_back(f);
    }
    all_frames.push_back(f);
    group.push_back(same_as);
  }
  if (beams.empty() && bodies.empty() && frames.empty())
    throw ParameterError(printable(t.path) +
                         ": nothing to draw: no beam node outputs (X.node[k].r_0), " +
                         "body centres (X.cm.r_0) or frames (X.r_0 with X.R.T) are recorded");

  // the rows shown: all, or evenly spaced ones with the first and the last
  const std::size_t rows = t.rows();
  if (rows == 0) throw ParameterError(printable(t.path) + ": holds no rows");
  const std::size_t shown = std::min(rows, std::max<std::size_t>(max_frames, 1));
  for (std::size_t j = 0; j < shown; ++j)
    sc.rows.push_back(shown == 1 ? 0 : (j * (rows - 1) + (shown - 1) / 2) / (shown - 1));
  sc.rows.back() = rows - 1;
  sc.rows.erase(std::unique(sc.rows.begin(), sc.rows.end()), sc.rows.end());
  for (std::size_t r : sc.rows) sc.times.push_back(t.columns[0][r]);

  // The magnified picture stays connected: each beam's deformation is magnified about its own
  // frame_a (beam_samples), and whatever hangs on beyond it is moved rigidly with its magnified
  // end. The components are walked through the model's nodes (the frames they share) from the
  // rigid ones (the world first); a beam entered at frame_b keeps that end in place instead.
  const Connections net = connections(all_frames, group, beams);
  std::vector<std::vector<BeamSample>> drawn(beams.size());
  std::vector<Scene::Beam> out_beams(beams.size());
  for (std::size_t i = 0; i < beams.size(); ++i) {
    out_beams[i].name = beams[i].name;
  }
  std::vector<double> lengths(beams.size(), 0.0);
  for (std::size_t r : sc.rows) {
    const Placement place = placement(net, beams, r, scale);
    for (std::size_t i = 0; i < beams.size(); ++i) {
      const BeamColumns& b = beams[i];
      std::vector<BeamNode> nodes;
      for (std::size_t k = 0; k < b.r.size(); ++k)
        nodes.push_back({b.r[k].at(r), b.u[k].at(r), b.theta[k].at(r)});
      // the section's y axis: the tangent frame's (row 2 of R.T), else any normal
      const Vec3d y_axis = b.frame.ok() ? b.frame.rows[1].at(r) : Vec3d(0, 1, 0);
      std::vector<BeamSample> samples = beam_samples(nodes, y_axis, scale, per_element(b.r.size()));
      const Affine& move = place.segment[i];
      for (BeamSample& p : samples) {
        p.p = move(p.p);
        p.ey = move.A * p.ey;
        p.ez = move.A * p.ez;
        sc.take(p.p);
      }
      out_beams[i].frames.push_back(std::move(samples));
      if (lengths[i] == 0.0)
        for (std::size_t k = 0; k + 1 < nodes.size(); ++k)
          lengths[i] += ((nodes[k + 1].r - nodes[k + 1].u) - (nodes[k].r - nodes[k].u)).norm();
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (sc.bodies.size() < bodies.size()) {
        sc.bodies.emplace_back();
        sc.bodies.back().name = bodies[i].name;
        sc.bodies.back().mass = bodies[i].mass ? (*bodies[i].mass)[0] : 0.0;
      }
      const Affine& move = place.component(bodies[i].name);
      sc.bodies[i].cm.push_back(move(bodies[i].cm.at(r)));
      sc.bodies[i].frame_a.push_back(move(bodies[i].frame_a.at(r)));
      sc.take(sc.bodies[i].cm.back());
      sc.take(sc.bodies[i].frame_a.back());
    }
    for (std::size_t g = 0; g < frames.size(); ++g) {
      if (sc.frames.size() < frames.size()) {
        sc.frames.emplace_back();
        sc.frames.back().name = frames[g].name;
      }
      const Affine& move = place.frame[g];
      Mat3d m;
      for (int k = 0; k < 3; ++k) m.row(k) = (move.A * frames[g].rows[k].at(r)).transpose();
      sc.frames[g].p.push_back(move(frames[g].r.at(r)));
      sc.frames[g].rows.push_back(m);
      sc.take(sc.frames[g].p.back());
    }
  }
  for (std::size_t i = 0; i < beams.size(); ++i) {
    Scene::Beam& out = out_beams[i];
    out.samples = static_cast<int>(out.frames.front().size());
    // a StiffBeam or FE body records no section: a square of 2 % of its length
    const double fallback = 0.02 * std::max(lengths[i], 1e-3);
    auto side = [&](const std::vector<double>* c, const char* what) {
      if (!c) return fallback;
      const double v = c->empty() ? NAN : (*c)[0];
      if (v > 0.0 && v <= kMaxCoordinate) return v;
      std::cerr << "warning: " << printable(t.path) << ": " << printable(out.name) << ".shape."
                << what << " is " << exact_text(v) << ", not a positive size up to "
                << exact_text(kMaxCoordinate) << " m; drawn " << exact_text(fallback)
                << " m (2 % of its length)\n";
      return fallback;
    };
    out.height = side(beams[i].height, "height");
    out.width = side(beams[i].width, "width");
    sc.beams.push_back(std::move(out));
  }
  // every value drawn must be a number the page can draw: a run that blew up is shown up to the
  // first bad row
  auto finite = [](const Vec3d& v) {
    return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxCoordinate;
  };
  std::size_t good = sc.rows.size();
  for (std::size_t i = 0; i < sc.rows.size() && good == sc.rows.size(); ++i) {
    bool ok = true;
    for (const auto& b : sc.beams)
      for (const BeamSample& s : b.frames[i])
        ok = ok && finite(s.p) && finite(s.ey) && finite(s.ez);
    for (const auto& b : sc.bodies) ok = ok && finite(b.cm[i]) && finite(b.frame_a[i]);
    for (const auto& f : sc.frames) ok = ok && finite(f.p[i]) && f.rows[i].allFinite();
    if (!ok) good = i;
  }
  if (good == 0)
    throw ParameterError(printable(t.path) +
                         ": the first row holds positions that are not numbers or lie beyond " +
                         exact_text(kMaxCoordinate) + " m, which a page cannot draw");
  if (good < sc.rows.size()) {
    std::cerr << "warning: " << printable(t.path)
              << ": positions that are not numbers or lie beyond " << exact_text(kMaxCoordinate)
              << " m from t = " << exact_text(sc.times[good]) << " s on; shown up to the row "
              << "before\n";
    sc.rows.resize(good);
    sc.times.resize(good);
    for (auto& b : sc.beams) b.frames.resize(good);
    for (auto& b : sc.bodies) b.cm.resize(good), b.frame_a.resize(good);
    for (auto& f : sc.frames) f.p.resize(good), f.rows.resize(good);
    sc.lo = Vec3d::Constant(HUGE_VAL);
    sc.hi = Vec3d::Constant(-HUGE_VAL);
    for (const auto& b : sc.beams)
      for (const auto& fr : b.frames)
        for (const BeamSample& s : fr) sc.take(s.p);
    for (const auto& b : sc.bodies)
      for (std::size_t i = 0; i < b.cm.size(); ++i) sc.take(b.cm[i]), sc.take(b.frame_a[i]);
    for (const auto& f : sc.frames)
      for (const Vec3d& p : f.p) sc.take(p);
  }
  // a body as a steel sphere of its mass, kept visible: 1 % to 5 % of the scene's size
  const double size = std::max((sc.hi - sc.lo).norm(), 1e-3);
  for (auto& b : sc.bodies) {
    if (!(b.mass >= 0.0 && std::isfinite(b.mass))) {
      std::cerr << "warning: " << printable(t.path) << ": " << printable(b.name) << ".m is "
                << exact_text(b.mass) << ", not a mass; drawn at 2 % of the scene's size\n";
      b.radius = 0.02 * size;
      continue;
    }
    b.radius =
        std::clamp(std::cbrt(3.0 * b.mass / (4.0 * M_PI * 7800.0)), 0.01 * size, 0.05 * size);
  }
  return sc;
}

// (unused in a build without the viewer page)
[[maybe_unused]] std::string scene_json(const Scene& sc, const std::string& title,
                                        const std::string& source, double scale) {
  std::string j =
      "{\"title\":" + json_string(title) + ",\"source\":" + json_string(source) + ",\"scale\":";
  Numbers{j}(scale);
  j += ",\"times\":[";
  {
    Numbers n(j);
    for (double t : sc.times) n(t);
  }
  j += "],\"beams\":[";
  for (std::size_t b = 0; b < sc.beams.size(); ++b) {
    const Scene::Beam& beam = sc.beams[b];
    j += (b ? ",{" : "{") + std::string("\"name\":") + json_string(beam.name) + ",\"width\":";
    Numbers{j}(beam.width);
    j += ",\"height\":";
    Numbers{j}(beam.height);
    j += ",\"samples\":" + std::to_string(beam.samples);
    for (const char* field : {"p", "ey", "ez"}) {
      j += std::string(",\"") + field + "\":[";
      Numbers n(j);
      for (const auto& frame : beam.frames)
        for (const BeamSample& s : frame) n(field[0] == 'p' ? s.p : field[1] == 'y' ? s.ey : s.ez);
      j += "]";
    }
    j += "}";
  }
  j += "],\"bodies\":[";
  for (std::size_t b = 0; b < sc.bodies.size(); ++b) {
    const Scene::Body& body = sc.bodies[b];
    j += (b ? ",{" : "{") + std::string("\"name\":") + json_string(body.name) + ",\"radius\":";
    Numbers{j}(body.radius);
    j += ",\"cm\":[";
    {
      Numbers n(j);
      for (const Vec3d& p : body.cm) n(p);
    }
    j += "],\"frame_a\":[";
    {
      Numbers n(j);
      for (const Vec3d& p : body.frame_a) n(p);
    }
    j += "]}";
  }
  j += "],\"frames\":[";
  for (std::size_t f = 0; f < sc.frames.size(); ++f) {
    const Scene::Axes& a = sc.frames[f];
    j += (f ? ",{" : "{") + std::string("\"name\":") + json_string(a.name) + ",\"p\":[";
    {
      Numbers n(j);
      for (const Vec3d& p : a.p) n(p);
    }
    j += "],\"R\":[";
    {
      Numbers n(j);
      for (const Mat3d& m : a.rows)
        for (int r = 0; r < 3; ++r) n(Vec3d(m.row(r).transpose()));
    }
    j += "]}";
  }
  j += "],\"bounds\":{\"min\":[";
  Numbers{j}(sc.lo);
  j += "],\"max\":[";
  Numbers{j}(sc.hi);
  j += "]}}";
  return j;
}

/// Text for an XML attribute.
std::string xml_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

/// The VTK series: DIR/STEM.pvd listing DIR/STEM_NNNN.vtp, one PolyData per row shown.
void write_vtk(const Scene& sc, const std::string& dir, const std::string& stem) {
  std::filesystem::create_directories(dir);
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<Collection>\n";
  for (std::size_t i = 0; i < sc.rows.size(); ++i) {
    char file[64];
    std::snprintf(file, sizeof file, "_%04zu.vtp", i);
    const std::string name = stem + file;
    // points: per beam its samples, then their section corners (4 each); per body its centre and
    // frame_a; per frame its origin and its three axis tips
    std::vector<Vec3d> points;
    std::vector<std::vector<int>> lines, polys;
    std::vector<int> line_part, poly_part;
    int part = 0;
    const double size = std::max((sc.hi - sc.lo).norm(), 1e-3);
    for (const Scene::Beam& b : sc.beams) {
      const auto& s = b.frames[i];
      const int first = static_cast<int>(points.size());
      std::vector<int> line;
      for (std::size_t k = 0; k < s.size(); ++k) {
        line.push_back(first + static_cast<int>(k));
        points.push_back(s[k].p);
      }
      lines.push_back(line);
      line_part.push_back(part);
      const int corners = static_cast<int>(points.size());
      for (const BeamSample& p : s)
        for (auto [cy, cz] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}})
          points.push_back(p.p + 0.5 * (cy * b.height * p.ey + cz * b.width * p.ez));
      for (std::size_t k = 0; k + 1 < s.size(); ++k)
        for (int c = 0; c < 4; ++c) {
          const int a0 = corners + 4 * static_cast<int>(k);
          polys.push_back({a0 + c, a0 + (c + 1) % 4, a0 + 4 + (c + 1) % 4, a0 + 4 + c});
          poly_part.push_back(part);
        }
      ++part;
    }
    for (const Scene::Body& b : sc.bodies) {
      const int first = static_cast<int>(points.size());
      points.push_back(b.cm[i]);
      points.push_back(b.frame_a[i]);
      lines.push_back({first + 1, first});
      line_part.push_back(part++);
    }
    for (const Scene::Axes& f : sc.frames) {
      const int first = static_cast<int>(points.size());
      points.push_back(f.p[i]);
      for (int a = 0; a < 3; ++a) {
        points.push_back(f.p[i] + 0.03 * size * Vec3d(f.rows[i].row(a).transpose()));
        lines.push_back({first, first + 1 + a});
        line_part.push_back(part);
      }
      ++part;
    }
    std::ostringstream v;
    v << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\""
      << points.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << lines.size()
      << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << polys.size() << "\">\n"
      << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    v.precision(9);
    for (const Vec3d& p : points) v << p(0) << " " << p(1) << " " << p(2) << "\n";
    v << "</DataArray>\n</Points>\n";
    auto cells = [&](const char* tag, const std::vector<std::vector<int>>& c) {
      v << "<" << tag << ">\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
      for (const auto& cell : c) {
        for (int p : cell) v << p << " ";
        v << "\n";
      }
      v << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
      std::size_t offset = 0;
      for (const auto& cell : c) v << (offset += cell.size()) << " ";
      v << "\n</DataArray>\n</" << tag << ">\n";
    };
    // cell data in VTK's cell order: lines, then polygons
    v << "<CellData Scalars=\"part\">\n<DataArray type=\"Int32\" Name=\"part\" format=\"ascii\">\n";
    for (int p : line_part) v << p << " ";
    for (int p : poly_part) v << p << " ";
    v << "\n</DataArray>\n</CellData>\n";
    cells("Lines", lines);
    cells("Polys", polys);
    v << "</Piece>\n</PolyData>\n</VTKFile>\n";
    write_output_file(dir + "/" + name, v.str());
    pvd << "<DataSet timestep=\"" << exact_text(sc.times[i]) << "\" part=\"0\" file=\""
        << xml_text(name) << "\"/>\n";
  }
  pvd << "</Collection>\n</VTKFile>\n";
  write_output_file(dir + "/" + stem + ".pvd", pvd.str());
}

}  // namespace

int view(const ViewArgs& a) {
  const double scale = a.scale.empty() ? 1.0
                                       : number_option("--scale", a.scale,
                                                       "a positive finite number", positive_finite);
  const double frames =
      a.max_frames.empty()
          ? 600.0
          : number_option("--max-frames", a.max_frames, "a whole number from 1 to 1e5",
                          [](double v) { return v >= 1.0 && v <= 1e5 && v == std::floor(v); });
  const ResultTable t = read_results(a.results);
  for (const std::string& w : t.warnings) std::cerr << "warning: " << w << "\n";
  const Scene sc = make_scene(t, scale, static_cast<std::size_t>(frames));
  const std::filesystem::path source(a.results);
  const std::string stem = source.stem().string();
  std::size_t points = 0;
  for (const auto& b : sc.beams) points += static_cast<std::size_t>(b.samples);
  const std::string what = std::to_string(sc.beams.size()) + " beams (" + std::to_string(points) +
                           " points), " + std::to_string(sc.bodies.size()) + " bodies, " +
                           std::to_string(sc.frames.size()) + " frames, " +
                           std::to_string(sc.times.size()) + " of " + std::to_string(t.rows()) +
                           " rows, deformation ×" + exact_text(scale);
  if (!a.vtk.empty()) {
    write_vtk(sc, a.vtk, stem);
    std::cout << "wrote " << a.vtk << "/" << stem << ".pvd and " << sc.times.size()
              << " .vtp files: " << what << "\n";
  }
  if (!a.vtk.empty() && a.out.empty()) return 0;  // only the VTK series was asked for
#ifdef FLEXFRAME_HAVE_VIEWER
  std::string page;
  for (const char* const* chunk = kViewerPage; *chunk; ++chunk) page += *chunk;
  const std::string placeholder = "/*FLEXFRAME_DATA*/null";
  const std::size_t at = page.find(placeholder);
  if (at == std::string::npos)
    throw std::logic_error("the built-in viewer page has no data placeholder");
  page.replace(at, placeholder.size(), scene_json(sc, stem, source.filename().string(), scale));
  const std::string out =
      a.out.empty() ? std::filesystem::path(a.results).replace_extension(".html").string() : a.out;
  refuse_overwriting_input("--out", out, a.results);
  write_output_file(out, page);
  std::cout << "wrote " << out << " (" << (page.size() + 512 * 1024) / (1024 * 1024)
            << " MB, opens offline in a browser): " << what << "\n";
  return 0;
#else
  throw ParameterError(
      "view: this flexframe was built without the viewer page (three.js was not found in "
      "viewer/node_modules: run scripts/install-deps.sh, which runs npm ci there, then cmake "
      "again and rebuild); "
      "--vtk DIR still writes the VTK series");
#endif
}

}  // namespace flexframe::cli
