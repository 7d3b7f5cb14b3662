// The procedural fields' entries in the builtin table: Perlin noise, fBm and
// turbulence, bias and gain, the solid textures (stripes, checker, wood, marble) and
// the value transfer functions ramp and lut (lists or a table file), all expanded into
// DAG nodes (Op::Noise plus existing ops); see docs/scene-language.md, "Procedural
// fields".
#include "elaborate.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace field::lang {

namespace {

Value S(NodeId id) { return Value::scalar(id); }

// An entry whose arity error reads "'name' expects 3 arguments (v, lo, hi), got 2".
Builtin fixed(const char* name, size_t k, const char* signature,
              std::function<Value(Call&)> handler) {
  return entry(name, Arity::exactly(k), std::move(handler),
               plural(k, "argument") + " " + signature);
}

NodeId noiseAt(Call& c, const Value& p, double s) {
  Dag& d = c.dag();
  return d.make(Op::Noise, d.mul(p.v[0], c.K(s)), d.mul(p.v[1], c.K(s)), d.mul(p.v[2], c.K(s)));
}

// sum_{i < octaves} gain^i * g(noise(lacunarity^i * p)), g = identity or abs
NodeId octaveSum(Call& c, const Value& p, size_t first, bool absolute) {
  Dag& d = c.dag();
  double oct = c.constArg(first);
  if (!(oct >= 1 && oct <= 32 && oct == std::floor(oct)))
    throw SceneError(c.at(first).loc, "the octave count of '" + c.fn.name +
                                          "' must be an integer from 1 to 32");
  double lac = c.positiveArg(first + 1), gain = c.constArg(first + 2);
  NodeId sum = c.K(0);
  double freq = 1, amp = 1;
  for (int i = 0; i < static_cast<int>(oct); ++i) {
    NodeId t = noiseAt(c, p, freq);
    if (absolute) t = d.make(Op::Abs, t);
    sum = d.add(sum, d.mul(c.K(amp), t));
    freq *= lac;
    amp *= gain;
  }
  return sum;
}

// Perlin's bias: t^(ln b / ln 0.5) on t clamped to [0, 1]; b in (0, 1) so the
// exponent is positive: bias(b, 0) = 0, bias(b, 1) = 1, bias(b, 0.5) = b.
NodeId biasOf(Call& c, double b, NodeId t) {
  return c.dag().pow(clamp01(c.dag(), t), c.K(std::log(b) / std::log(0.5)));
}

NodeId fract(Dag& d, NodeId v) { return d.sub(v, d.make(Op::Floor, v)); }

NodeId stripesOf(Call& c, NodeId v, NodeId freq) {  // (1 + sin(2 pi freq v)) / 2
  Dag& d = c.dag();
  NodeId s = d.make(Op::Sin, d.mul(d.mul(c.K(2 * M_PI), freq), v));
  return d.add(c.K(0.5), d.mul(c.K(0.5), s));
}


// y0 + sum_i (y_{i+1} - y_i) * clamp((v - x_i) / (x_{i+1} - x_i), 0, 1)
NodeId lutNodes(Dag& d, NodeId v, const std::vector<double>& xs, const std::vector<double>& ys) {
  NodeId sum = d.constant(ys[0]);
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    double dy = ys[i + 1] - ys[i];
    if (dy == 0) continue;
    NodeId t = clamp01(d, d.div(d.sub(v, d.constant(xs[i])), d.constant(xs[i + 1] - xs[i])));
    sum = d.add(sum, d.mul(d.constant(dy), t));
  }
  return sum;
}

// A lookup table file: one row per line, "x y1 y2 ..." (spaces, tabs or commas), '#'
// comments and blank lines ignored; x strictly increasing. `column` 1 is y1.
// Returns the path read.
std::string readLutFile(const Expr& nameExpr, int column, std::vector<double>& xs,
                        std::vector<double>& ys) {
  fs::path target(nameExpr.name);
  if (target.is_relative() && nameExpr.loc.file)
    target = fs::path(nameExpr.loc.file->path).parent_path() / target;
  std::string shown = target.lexically_normal().string();
  std::ifstream in(shown);
  if (!in) throw SceneError(nameExpr.loc, "cannot read lookup table '" + shown + "': " + std::strerror(errno ? errno : ENOENT));
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (auto h = line.find('#'); h != std::string::npos) line.erase(h);
    for (char& c : line)
      if (c == ',' || c == '\t' || c == '\r') c = ' ';
    std::istringstream ss(line);
    std::vector<double> row;
    std::string tok;
    while (ss >> tok) {
      double val;
      if (!parseNumber(tok, val) || !std::isfinite(val))
        throw SceneError(nameExpr.loc, shown + ":" + std::to_string(lineNo) + ": '" + tok + "' is not a number");
      row.push_back(val);
    }
    if (row.empty()) continue;
    if (int(row.size()) < column + 1)
      throw SceneError(nameExpr.loc, shown + ":" + std::to_string(lineNo) + ": " + plural(row.size(), "column") +
                                         ", expected x and at least " + std::to_string(column) + " y column(s)");
    if (!xs.empty() && !(row[0] > xs.back()))
      throw SceneError(nameExpr.loc, shown + ":" + std::to_string(lineNo) + ": the x values must be strictly increasing (" +
                                         fmt(row[0]) + " follows " + fmt(xs.back()) + ")");
    xs.push_back(row[0]);
    ys.push_back(row[size_t(column)]);
  }
  if (xs.empty()) throw SceneError(nameExpr.loc, "lookup table '" + shown + "' has no rows");
  return shown;
}
Value lut(Call& c) {
  // lut(v, [x0, ...], [y0, ...]) =
  //   y0 + sum_i (y_{i+1} - y_i) * clamp((v - x_i) / (x_{i+1} - x_i), 0, 1)
  const size_t argc = c.argc();
  std::vector<double> tab[2];
  if (c.at(1).kind == Expr::Kind::String) {
    // lut(v, "table.txt" [, column]): the table from a text file (see the docs).
    NodeId v = c.scalar(0);
    int column = argc == 3 ? int(c.constArg(2)) : 1;
    if (argc == 3 && !(c.constArg(2) >= 1 && std::floor(c.constArg(2)) == c.constArg(2)))
      throw SceneError(c.at(2).loc, "the lut column must be a whole number >= 1 (1 = the first y column)");
    c.el.scene().dataFiles.push_back(readLutFile(c.at(1), column, tab[0], tab[1]));
    return S(lutNodes(c.dag(), v, tab[0], tab[1]));
  }
  if (argc != 3) c.arityError();
  NodeId v = c.scalar(0);
  for (int a = 0; a < 2; ++a) {
    const Expr& le = c.at(1 + a);
    const char* which = a == 0 ? "x" : "y";
    if (le.kind != Expr::Kind::List)
      throw SceneError(le.loc, "argument " + std::to_string(2 + a) + " of 'lut' must be a list [" +
                                   which + "0, " + which + "1, ...] of constants");
    if (le.args.empty()) throw SceneError(le.loc, "a lut table needs at least one entry");
    for (const ExprPtr& x : le.args)
      tab[a].push_back(c.el.constScalar(*x, c.sc, std::string("a lut ") + which + " value"));
  }
  if (tab[0].size() != tab[1].size())
    throw SceneError(c.at(2).loc, "the lut tables differ in length: " +
                                      plural(tab[0].size(), "x value") + " and " +
                                      plural(tab[1].size(), "y value"));
  for (size_t i = 1; i < tab[0].size(); ++i)
    if (!(tab[0][i] > tab[0][i - 1]))
      throw SceneError(c.at(1).args[i]->loc,
                       "the lut x values must be strictly increasing (" + fmt(tab[0][i]) +
                           " follows " + fmt(tab[0][i - 1]) + ")");
  return S(lutNodes(c.dag(), v, tab[0], tab[1]));
}

}  // namespace

std::vector<Builtin> proceduralBuiltins() {
  std::vector<Builtin> t;
  t.push_back(entry("noise", Arity::either(1, 3), [](Call& c) {
    Dag& d = c.dag();
    if (c.argc() == 3) {
      NodeId a = c.scalar(0), b = c.scalar(1);
      return S(d.make(Op::Noise, a, b, c.scalar(2)));
    }
    Value p = c.point(0);
    return S(d.make(Op::Noise, p.v[0], p.v[1], p.v[2]));
  }, "1 argument (a vec3) or 3 scalars"));
  for (const char* name : {"fbm", "turbulence"}) {
    const bool absolute = name[0] == 't';
    t.push_back(fixed(name, 4, "(p, octaves, lacunarity, gain)", [absolute](Call& c) {
      Value p = c.point(0);
      return S(octaveSum(c, p, 1, absolute));
    }));
  }
  t.push_back(fixed("bias", 2, "(b, t)", [](Call& c) {
    double b = c.openUnit(0);
    return S(biasOf(c, b, c.scalar(1)));
  }));
  t.push_back(fixed("gain", 2, "(g, t)", [](Call& c) {
    // Perlin's gain: t < 0.5 ? bias(1-g, 2t)/2 : 1 - bias(1-g, 2-2t)/2
    Dag& d = c.dag();
    double g = c.openUnit(0);
    NodeId t = clamp01(d, c.scalar(1));
    NodeId lo = d.mul(c.K(0.5), biasOf(c, 1 - g, d.mul(c.K(2), t)));
    NodeId hi = d.sub(c.K(1), d.mul(c.K(0.5), biasOf(c, 1 - g, d.sub(c.K(2), d.mul(c.K(2), t)))));
    return S(d.select(d.make(Op::Lt, t, c.K(0.5)), lo, hi));
  }));
  t.push_back(fixed("stripes", 2, "(v, freq)", [](Call& c) {
    NodeId v = c.scalar(0);
    return S(stripesOf(c, v, c.scalar(1)));
  }));
  t.push_back(fixed("checker", 2, "(p, size)", [](Call& c) {
    Dag& d = c.dag();
    Value p = c.point(0);
    double inv = 1.0 / c.positiveArg(1);
    NodeId sum = c.K(0);
    for (int k = 0; k < 3; ++k) sum = d.add(sum, d.make(Op::Floor, d.mul(p.v[k], c.K(inv))));
    return S(d.make(Op::Mod, sum, c.K(2)));
  }));
  t.push_back(fixed("wood", 3, "(p, rings, turbulence)", [](Call& c) {
    // fract(rings * (sqrt(px^2 + py^2) + turbulence * noise(p)))
    Dag& d = c.dag();
    Value p = c.point(0);
    NodeId rings = c.scalar(1), amount = c.scalar(2);
    NodeId r = d.make(Op::Sqrt, d.add(d.make(Op::Square, p.v[0]), d.make(Op::Square, p.v[1])));
    return S(fract(d, d.mul(rings, d.add(r, d.mul(amount, noiseAt(c, p, 1))))));
  }));
  t.push_back(fixed("marble", 3, "(p, freq, turbulence)", [](Call& c) {
    // stripes(px + turbulence * turbulence(p, 4, 2, 0.5), freq)
    Dag& d = c.dag();
    Value p = c.point(0);
    NodeId freq = c.scalar(1), amount = c.scalar(2);
    NodeId turb = c.K(0);
    for (int i = 0; i < 4; ++i) {
      NodeId octave = d.make(Op::Abs, noiseAt(c, p, std::ldexp(1.0, i)));
      turb = d.add(turb, d.mul(c.K(std::ldexp(1.0, -i)), octave));
    }
    return S(stripesOf(c, d.add(p.v[0], d.mul(amount, turb)), freq));
  }));
  t.push_back(fixed("ramp", 3, "(v, lo, hi)", [](Call& c) {
    // clamp((v - lo) / (hi - lo), 0, 1), constants lo < hi
    Dag& d = c.dag();
    NodeId v = c.scalar(0);
    double lo = c.constArg(1), hi = c.constArg(2);
    if (!(lo < hi))
      throw SceneError(c.at(2).loc, "the ramp needs lo < hi (got lo = " + fmt(lo) +
                                        ", hi = " + fmt(hi) + ")");
    return S(clamp01(d, d.div(d.sub(v, c.K(lo)), c.K(hi - lo))));
  }));
  t.push_back(entry("lut", Arity::range(2, 3), lut,
                    "3 arguments (v, [x0, x1, ...], [y0, y1, ...]) or (v, \"table.txt\" [, column])"));
  return t;
}

}  // namespace field::lang
