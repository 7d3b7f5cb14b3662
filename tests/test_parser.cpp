// The .cvg scene language: lexer, parser, name resolution, elaboration, diagnostics.
#include "field/scene.h"
#include "field/parser.h"

#include <gtest/gtest.h>

#include "support/scene_errors.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

using namespace field;

namespace {

using testsupport::expectError;

double at(const Scene& s, NodeId n, double x, double y, double z) {
  return s.dag->evalReference(n, x, y, z);
}
double fieldAt(const Scene& s, const std::string& name, double x, double y, double z) {
  auto it = s.fields.find(name);
  EXPECT_NE(it, s.fields.end()) << name;
  return it == s.fields.end() ? NAN : at(s, it->second, x, y, z);
}

struct TempDir {
  std::filesystem::path dir;
  TempDir() {
    char tmpl[] = "/tmp/fieldvol_parser_XXXXXX";
    char* d = mkdtemp(tmpl);
    dir = d ? d : "/tmp";
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string write(const std::string& rel, const std::string& text) const {
    std::filesystem::path p = dir / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
};

std::string fig1aPath() {
  std::filesystem::path src(__FILE__);
  return (src.parent_path().parent_path() / "data" / "scenes" / "fig1a.cvg").string();
}

// The paper's formulas, written out by hand.
const double kA = 0.25;
double paperC(double r) {
  return r < 1 ? (-4 * std::pow(r, 6) + 17 * std::pow(r, 4) - 22 * r * r + 9) / 9 : 0;
}
double paperF(double x, double y, double z) {
  double f1 = 1 - 2 * std::sqrt((x + kA) * (x + kA) + y * y + z * z);
  double f2 = 1 - 2 * std::sqrt((x - kA) * (x - kA) + y * y + z * z);
  return paperC(1 - f1) + paperC(1 - f2);
}
double paperR(double x) { return std::fabs(x + kA) <= 0.5 ? 1 - 2 * std::fabs(x + kA) : 0; }
double paperG(double x) { return std::fabs(x - kA) <= 0.5 ? 1 - 2 * std::fabs(x - kA) : 0; }
double paperB(double y) { return std::fmod(std::floor(30 * std::fabs(y)), 2.0); }
double paperBottomGeo(double x, double y, double z) {
  double q = 4 * x * x - 3 * y * y + 4 * z * z;
  return q >= 0 ? 1 - 2 * std::sqrt(q) : 1;
}

}  // namespace

// ------------------------------------------------------------------ diagnostics

TEST(ParserLex, UnexpectedCharacter) {
  EXPECT_DIAG("param a = 1\nfield F = x @ 1\n", 2, 13, "unexpected character '@'");
}

TEST(ParserLex, UnterminatedString) {
  EXPECT_DIAG("param a = 1\n  include \"other.cvg\n", 2, 11, "unterminated string");
}

TEST(ParserLex, MalformedNumber) {
  EXPECT_DIAG("field F = 1 + 1e+ * x\n", 1, 15, "malformed number '1e+'");
  EXPECT_DIAG("field F = 2x\n", 1, 11, "malformed number '2x'");
  EXPECT_DIAG("field F = 1.2.3\n", 1, 11, "malformed number '1.2.3'");
}

TEST(ParserSyntax, ExpectedFound) {
  EXPECT_DIAG("field F = 1 +\n}\n", 2, 1, "expected an expression, found '}'");
  EXPECT_DIAG("field F = (x + 1\nfield G = 2\n", 2, 1, "expected ')', found 'field'");
  EXPECT_DIAG("param a 1\n", 1, 9, "expected '=', found number '1'");
  EXPECT_DIAG("  F = 1\n", 1, 3, "expected a statement");
  EXPECT_DIAG("object o { opacity = 1 ", 1, 24, "expected a key or '}', found end of file");
}

TEST(ParserSyntax, KeywordAsName) {
  EXPECT_DIAG("field render = 1\n", 1, 7, "'render' is a keyword");
}

TEST(SceneDiag, UnknownName) {
  EXPECT_DIAG("field F2 = x\nfield G = F3 + 1\n", 2, 11, "unknown name 'F3'; did you mean 'F2'?");
  SceneError e = expectError("object o { opacity = qqqq }\n");
  EXPECT_EQ(e.message(), "unknown name 'qqqq'");
}

TEST(SceneDiag, UnknownFunction) {
  EXPECT_DIAG("object o { opacity = 1 - sqr(x) }\n", 1, 26, "unknown function 'sqr'; did you mean 'sqrt'?");
}

TEST(SceneDiag, UnknownNameInUnusedFn) {
  EXPECT_DIAG("fn f(r) = r + s\nobject o { opacity = 1 }\n", 1, 15, "unknown name 's'");
}

TEST(SceneDiag, DuplicateDeclaration) {
  SceneError e = expectError("field F = x\nobject o { opacity = F }\nparam F = 1\n");
  EXPECT_EQ(e.location().line, 3);
  EXPECT_EQ(e.location().column, 7);
  EXPECT_EQ(e.message(), "duplicate declaration of 'F' (first declared as field at t.cvg:1:7)");
}

TEST(SceneDiag, BuiltinRedefinition) {
  EXPECT_DIAG("param a = 1\nfield sin = x\n", 2, 7, "'sin' is a builtin and cannot be redefined");
  EXPECT_DIAG("fn p(r) = r\n", 1, 4, "'p' is a builtin");
}

TEST(SceneDiag, FieldCycle) {
  SceneError e = expectError("field F = G\nfield G = 1 + F\nobject o { opacity = F }\n");
  EXPECT_EQ(e.location().line, 2);
  EXPECT_EQ(e.location().column, 15);
  EXPECT_EQ(e.message(), "cycle between fields: F -> G -> F");
  EXPECT_DIAG("field F = F + 1\n", 1, 11, "cycle between fields: F -> F");
  EXPECT_DIAG("param a = b\nparam b = a\n", 2, 11, "cycle between params: a -> b -> a");
}

TEST(SceneDiag, RecursiveFn) {
  EXPECT_DIAG("fn f(r) = r < 1 ? r : f(r - 1)\nobject o { opacity = f(x) }\n", 1, 23,
              "recursive fn 'f' (f -> f)");
  EXPECT_DIAG("fn f(r) = g(r)\nfn g(r) = f(r)\nobject o { opacity = f(x) }\n", 2, 11,
              "recursive fn 'f' (f -> g -> f)");
}

TEST(SceneDiag, BuiltinArity) {
  EXPECT_DIAG("object o { opacity = atan2(x) }\n", 1, 22, "'atan2' expects 2 arguments, got 1");
  EXPECT_DIAG("object o { opacity = max(x) }\n", 1, 22, "'max' expects at least 2 arguments, got 1");
  EXPECT_DIAG("object a { opacity = 1 }\nobject b = difference(a, a, a)\n", 2, 12,
              "'difference' expects 2 arguments, got 3");
}

TEST(SceneDiag, FnArity) {
  EXPECT_DIAG("fn f(a, b) = a + b\nobject o { opacity = f(x) }\n", 2, 22,
              "fn 'f' expects 2 arguments, got 1");
}

TEST(SceneDiag, TypeErrors) {
  EXPECT_DIAG("object o {\n  opacity = 1\n  red = p * 2\n}\n", 3, 9,
              "attribute 'red' must be a scalar field, found vec3");
  EXPECT_DIAG("object a { opacity = 1 }\nfield F = x + a\n", 2, 15,
              "operator '+' needs a scalar or vec3 operand, found object");
  EXPECT_DIAG("field F = 1 + p\n", 1, 11, "operator '+' cannot combine scalar and vec3");
  EXPECT_DIAG("field F = sqrt(p)\n", 1, 16, "argument 1 of 'sqrt' must be a scalar, found vec3");
  EXPECT_DIAG("field F = p.x + x.y\n", 1, 17, "'.y' needs a vec3, found scalar");
  EXPECT_DIAG("field F = p * p\n", 1, 11, "cannot multiply two vec3s");
  EXPECT_DIAG("object a { opacity = 1 }\nobject b = a + 1\n", 2, 12, "found object");
  EXPECT_DIAG("object b = 1 + x\n", 1, 12, "object 'b' must be an object term, found scalar");
  EXPECT_DIAG("field F = (1, 2)\n", 1, 11, "needs 3 components");
}

TEST(SceneDiag, NonConstantParam) {
  EXPECT_DIAG("param k = 2 * x\nobject o { opacity = k }\n", 1, 11,
              "param 'k' must be a constant expression");
  EXPECT_DIAG("object o { opacity = 1 }\nrender { step = y }\n", 2, 17,
              "'step' must be a constant expression");
}

TEST(SceneDiag, ListOutsideIsoband) {
  EXPECT_DIAG("field F = 1 + [1, 2]\n", 1, 15, "only allowed as the levels argument of isoband");
  EXPECT_DIAG("field F = isoband(x, [0.5, y], 0.1)\n", 1, 28, "an isoband level must be a constant");
}

TEST(SceneDiag, UnknownBlockKey) {
  EXPECT_DIAG("object o { opacity = 1 }\ncamera { eye = (0, 0, 3)\n  lookat = (0, 0, 0) }\n", 3, 3,
              "unknown key 'lookat' in the camera block");
  EXPECT_DIAG("render { sampling_distance = 0.01 colour = 1 }\n", 1, 35, "unknown key 'colour'");
  EXPECT_DIAG("light point { direction = (1, 1, 1) }\n", 1, 15, "unknown key 'direction'");
  EXPECT_DIAG("light spot { }\n", 1, 7, "unknown light kind 'spot'");
}

TEST(SceneDiag, DuplicateKeys) {
  EXPECT_DIAG("object o { opacity = 1 red = 1\n red = 0 }\n", 2, 2, "attribute 'red' set twice");
  EXPECT_DIAG("camera { fov = 30 fov = 40 }\n", 1, 19, "key 'fov' set twice");
  EXPECT_DIAG("object o { opacity = 1 }\ncamera { }\ncamera { }\n", 3, 1, "duplicate 'camera'");
}

TEST(SceneDiag, UnknownAttributes) {
  // A misspelt attribute is an error at the key, with the closest known name.
  EXPECT_DIAG("object o { opacity = 1\n  specualr = 0.5 }\n", 2, 3,
              "unknown attribute 'specualr' in object 'o'; did you mean 'specular'?");
  EXPECT_DIAG("object o { opacity = 1  colour = (1, 0, 0) }\n", 1, 25,
              "unknown attribute 'colour' in object 'o'; did you mean 'color'?");
  EXPECT_DIAG("object o { opacity = 1  recieves_shadows = 0 }\n", 1, 25,
              "did you mean 'receives_shadows'?");
  EXPECT_DIAG("object o { opacity = 1  temperature = 300 }\n", 1, 25,
              "(a user attribute is declared first: attribute temperature)");
  // Declared names are known (and suggested), wherever the declaration stands.
  Scene s = parseScene("t.cvg", "object o { opacity = 1  heat = 2 * x }\nattribute heat\n");
  ASSERT_EQ(s.objects.at("o").attributes.count("heat"), 1u);
  EXPECT_DOUBLE_EQ(at(s, s.objects.at("o").attributes.at("heat"), 0.25, 0, 0), 0.5);
  EXPECT_DIAG("attribute heat\nobject o { opacity = 1  heatt = 1 }\n", 2, 25,
              "did you mean 'heat'?");
  EXPECT_DIAG("attribute heat\nattribute heat\n", 2, 11, "attribute 'heat' declared twice (first at");
  EXPECT_DIAG("attribute red\n", 1, 11, "'red' is a standard attribute");
  EXPECT_DIAG("attribute visible\n", 1, 11, "'visible' is a standard attribute");
  EXPECT_DIAG("param attribute = 1\n", 1, 7, "'attribute' is a keyword");
}

TEST(SceneDiag, ColorIsAVec3) {
  Scene s = parseScene("t.cvg", "object o { opacity = 1  color = vec3(0.25, x, 0.75) }\n");
  const SpatialObject& o = s.objects.at("o");
  ASSERT_TRUE(o.has("red") && o.has("green") && o.has("blue"));
  EXPECT_DOUBLE_EQ(at(s, o.attributes.at("red"), 0, 0, 0), 0.25);
  EXPECT_DOUBLE_EQ(at(s, o.attributes.at("green"), 0.5, 0, 0), 0.5);
  EXPECT_DOUBLE_EQ(at(s, o.attributes.at("blue"), 0, 0, 0), 0.75);
  EXPECT_EQ(o.attributes.count("color"), 0u) << "color is not stored as an attribute";
  Scene t = parseScene("t.cvg", "object o { opacity = 1  color = (1, 0, 0.5) }\n");
  EXPECT_DOUBLE_EQ(at(t, t.objects.at("o").attributes.at("blue"), 0, 0, 0), 0.5);
  // A scalar colour, a vec3 channel, and a channel set both ways are errors.
  EXPECT_DIAG("object o { opacity = 1  color = 0.5 }\n", 1, 33,
              "attribute 'color' must be a vec3 (red, green, blue), found scalar");
  EXPECT_DIAG("object o { opacity = 1  red = (1, 0, 0) }\n", 1, 31,
              "found vec3; 'color' takes a vec3 for red, green and blue");
  EXPECT_DIAG("object o { opacity = 1  green = 1  color = (1, 0, 0) }\n", 1, 36,
              "attribute 'green' set twice in object 'o' ('color' sets red, green and blue)");
  EXPECT_DIAG("object o { opacity = 1  color = (1, 0, 0)  blue = 1 }\n", 1, 44,
              "attribute 'blue' set twice in object 'o' (first at t.cvg:1:25, by 'color')");
}

TEST(SceneDiag, SceneValuesMustBeFinite) {
  // Infinite after evaluation (a literal past double's range, an overflowing product):
  // an error at the value, not a black or Inf image.
  EXPECT_DIAG("object o { opacity = 1 }\nlight directional { intensity = 1e999 }\n", 2, 33,
              "'intensity' must be finite; it overflows to infinity");
  EXPECT_DIAG("param k = 1e200\nobject o { opacity = 1 }\nlight point { intensity = k * k }\n", 3,
              27, "'intensity' must be finite");
  EXPECT_DIAG("object o { opacity = 1 }\ncamera { eye = (0, 0, 1e308 * 10) }\n", 2, 16,
              "'eye' must be finite; its component z overflows to infinity");
  EXPECT_DIAG("object o { opacity = 1 }\nrender { background = (0, -1e999, 0) }\n", 2, 23,
              "'background' must be finite");
}

TEST(SceneDiag, MissingOpacity) {
  EXPECT_DIAG("param a = 1\nobject   blobs {\n  red = 1\n}\n", 2, 10,
              "object 'blobs' has no 'opacity' attribute");
}

TEST(SceneDiag, BadTransforms) {
  EXPECT_DIAG("object a { opacity = 1 }\nobject b = scale(a, 1, 0, 1)\n", 2, 21,
              "scale factors must be non-zero");
  EXPECT_DIAG("object a { opacity = 1 }\nobject b = rotate(a, 30, (0, 0, 0))\n", 2, 26,
              "rotation axis must be non-zero");
  EXPECT_DIAG("object a { opacity = 1 }\nobject b = translate(a, x, 0, 0)\n", 2, 25,
              "must be a constant expression");
  EXPECT_DIAG("object a { opacity = 1 }\nobject b = translate(a, 1, 0)\n", 2, 12,
              "'translate' expects 2 or 4 arguments");
}

TEST(SceneDiag, NoObjects) {
  SceneError e = expectError("param a = 1\n");
  EXPECT_FALSE(e.location().file);
  EXPECT_EQ(std::string(e.what()), "error: scene 't.cvg' declares no objects");
}

TEST(SceneDiag, OverrideUnknownParam) {
  SceneError e = expectError("param a = 1\nparam c = 2\nobject o { opacity = a }\n", {{"b", "0.3"}});
  EXPECT_FALSE(e.location().file);
  EXPECT_EQ(e.message(), "--set: the scene has no param 'b' (params: a, c)");
  EXPECT_EQ(std::string(e.what()), "error: --set: the scene has no param 'b' (params: a, c)");
}

TEST(SceneDiag, OverrideBadValue) {
  ParamOverrides m;
  EXPECT_THROW(parseOverride("a=abc", m), SceneError);
  EXPECT_THROW(parseOverride("a=", m), SceneError);
  EXPECT_THROW(parseOverride("a", m), SceneError);
  EXPECT_THROW(parseOverride("1a=2", m), SceneError);
  EXPECT_TRUE(m.empty());
  SceneError e = expectError("param a = 1\nobject o { opacity = a }\n", {{"a", "0.3x"}});
  EXPECT_EQ(e.message(), "--set a=0.3x: '0.3x' is not a number");
}

TEST(SceneDiag, IncludeCycle) {
  TempDir t;
  std::string a = t.write("a.cvg", "object o { opacity = 1 }\ninclude \"sub/b.cvg\"\n");
  std::string b = t.write("sub/b.cvg", "param k = 1\n  include \"../a.cvg\"\n");
  try {
    loadScene(a);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    ASSERT_TRUE(e.location().file);
    EXPECT_EQ(e.location().file->path, b);
    EXPECT_EQ(e.location().line, 2);
    EXPECT_EQ(e.location().column, 11);
    EXPECT_NE(e.message().find("include cycle: "), std::string::npos) << e.what();
  }
}

TEST(SceneDiag, MissingInclude) {
  EXPECT_DIAG("object o { opacity = 1 }\ninclude \"/nonexistent/zz.cvg\"\n", 2, 9,
              "cannot read included file '/nonexistent/zz.cvg'");
}

TEST(SceneDiag, MissingSceneFile) {
  try {
    loadScene("/nonexistent/dir/scene.cvg");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_FALSE(e.location().file);
    EXPECT_EQ(e.message().rfind("cannot read scene file '/nonexistent/dir/scene.cvg': ", 0), 0u)
        << e.what();
  }
}

TEST(SceneDiag, FormattedCaret) {
  SceneError e = expectError("param a = 1\nfield G = F3 + 1\n");
  EXPECT_EQ(std::string(e.what()),
            "t.cvg:2:11: error: unknown name 'F3'\n"
            "    2 | field G = F3 + 1\n"
            "      |           ^\n");
  EXPECT_EQ(formatDiagnostic(SourceLoc{}, "boom"), "error: boom");
}

// ------------------------------------------------------------------ positive tests

TEST(SceneParams, DefaultsAndOverrides) {
  const std::string text =
      "param b = 2*a + 1   # uses a param declared later\n"
      "param a = 0.25\n"
      "field F = b * x\n"
      "object o { opacity = F }\n";
  Scene s = parseScene("t.cvg", text);
  EXPECT_DOUBLE_EQ(s.params.at("a"), 0.25);
  EXPECT_DOUBLE_EQ(s.params.at("b"), 1.5);
  EXPECT_DOUBLE_EQ(fieldAt(s, "F", 2, 0, 0), 3.0);

  ParamOverrides ov;
  parseOverride("a=0.5", ov);
  EXPECT_EQ(ov.at("a"), "0.5");
  Scene s2 = parseScene("t.cvg", text, ov);
  EXPECT_DOUBLE_EQ(s2.params.at("a"), 0.5);
  EXPECT_DOUBLE_EQ(s2.params.at("b"), 2.0);
  EXPECT_DOUBLE_EQ(fieldAt(s2, "F", 2, 0, 0), 4.0);

  ParamOverrides ov2;
  parseOverride("b = -1e-1", ov2);
  Scene s3 = parseScene("t.cvg", text, ov2);
  EXPECT_DOUBLE_EQ(s3.params.at("b"), -0.1);
}

TEST(SceneParams, ParamsFoldToConstants) {
  Scene s = parseScene("t.cvg", "param a = sqrt(16) + 2^3\nfield F = a * 2\nobject o { opacity = 1 }\n");
  EXPECT_DOUBLE_EQ(s.params.at("a"), 12.0);
  EXPECT_TRUE(s.dag->isConst(s.fields.at("F"), 24.0));
}

TEST(SceneExpr, PrecedenceAndLiterals) {
  Scene s = parseScene("t.cvg",
                       "field A = -x^2\n"
                       "field B = 2^3^2\n"
                       "field C = 1 + 2*3 - 4/2 % 3\n"
                       "field D = x < 0 ? -1 : x == 0 ? 0 : 1\n"
                       "field E = 1 < 2 && 2 < 1 || !(x > 0)\n"
                       "field G = .5 + 1e-3 + 1.5e+1 + 2E1\n"
                       "field H = (p + vec3(1, 2, 3)).y * (2*p).z + (x, y, z).x\n"
                       "field I = 2^-1 + -2^2\n"
                       "object o { opacity = 1 }\n");
  EXPECT_DOUBLE_EQ(fieldAt(s, "A", 3, 0, 0), -9.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "B", 0, 0, 0), 512.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "C", 0, 0, 0), 5.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "D", -2, 0, 0), -1.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "D", 0, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "D", 5, 0, 0), 1.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "E", 1, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "E", -1, 0, 0), 1.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "G", 0, 0, 0), 0.5 + 1e-3 + 15 + 20);
  EXPECT_DOUBLE_EQ(fieldAt(s, "H", 1, 2, 3), 4 * 6 + 1);
  EXPECT_DOUBLE_EQ(fieldAt(s, "I", 0, 0, 0), 0.5 - 4);
}

TEST(SceneExpr, Builtins) {
  Scene s = parseScene("t.cvg",
                       "field A = min(x, y, z) + max(x, 3) + clamp(x, 0, 0.5)\n"
                       "field B = length(p) + dot(p, (1, 0, 0)) + distance(p, vec3(0, 0, 0))\n"
                       "field C = cross((1, 0, 0), (0, 1, 0)).z + normalize(p).x\n"
                       "field D = mod(x, 2) + x % 2 + pow(2, 3) + atan2(1, 1) * 4 / pi\n"
                       "field E = lerp(1, 3, 0.25) + mix(0, 10, x) + step(0.5, x) + sign(-x)\n"
                       "field G = select(x > 0, 7, 8) + smoothstep(0, 1, 0.5) + wyvill(0.5)\n"
                       "field H = isoband(x, [0.2, 0.5], 0.1)\n"
                       "field Z = normalize(vec3(0, 0, 0)).x\n"
                       "object o { opacity = 1 }\n");
  EXPECT_DOUBLE_EQ(fieldAt(s, "A", 1, 2, 3), 1 + 3 + 0.5);
  EXPECT_NEAR(fieldAt(s, "B", 3, 4, 0), 5 + 3 + 5, 1e-12);
  EXPECT_NEAR(fieldAt(s, "C", 3, 4, 0), 1 + 0.6, 1e-12);
  EXPECT_NEAR(fieldAt(s, "D", 3, 0, 0), 1 + 1 + 8 + 1, 1e-12);
  EXPECT_NEAR(fieldAt(s, "E", 1, 0, 0), 1.5 + 10 + 1 - 1, 1e-12);
  EXPECT_NEAR(fieldAt(s, "G", 1, 0, 0), 7 + 0.5 + 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(fieldAt(s, "H", 0.24, 0, 0), 1.0);   // |0.24 - 0.2| <= 0.05
  EXPECT_DOUBLE_EQ(fieldAt(s, "H", 0.26, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "H", 0.549, 0, 0), 1.0);
  EXPECT_DOUBLE_EQ(fieldAt(s, "Z", 1, 1, 1), 0.0);     // normalize of 0 is 0
}

TEST(SceneFn, Inlining) {
  Scene s = parseScene("t.cvg",
                       "param r = 5\n"
                       "fn f(r) = r + 1                # the parameter shadows the param\n"
                       "fn sq(v) = v*v\n"
                       "fn len2(v) = dot(v, v)         # vec3 argument\n"
                       "fn shift(v, d) = v + vec3(d, 0, 0)\n"
                       "fn g(x) = x * 10               # shadows the builtin x\n"
                       "field A = f(1) + sq(x) + r\n"
                       "field B = len2(shift(p, 1))\n"
                       "field C = g(2) + g(y)\n"
                       "object o { opacity = 1 }\n");
  EXPECT_DOUBLE_EQ(fieldAt(s, "A", 3, 0, 0), 2 + 9 + 5);
  EXPECT_DOUBLE_EQ(fieldAt(s, "B", 1, 2, 0), 4 + 4);
  EXPECT_DOUBLE_EQ(fieldAt(s, "C", 0, 3, 0), 20 + 30);
}

TEST(SceneOrder, DeclarationsInAnyOrder) {
  Scene s = parseScene("t.cvg",
                       "scene = union(o2, o)\n"
                       "object o2 = translate(o, 1, 0, 0)\n"
                       "object o { opacity = F  red = x }\n"
                       "field F = G * k\n"
                       "field G = C(x)\n"
                       "fn C(r) = r*r\n"
                       "param k = 2\n");
  EXPECT_EQ(s.objects.size(), 2u);
  EXPECT_DOUBLE_EQ(at(s, s.objects.at("o").opacity, 3, 0, 0), 18.0);
  EXPECT_DOUBLE_EQ(at(s, s.objects.at("o2").opacity, 3, 0, 0), 8.0);   // F(x - 1)
  EXPECT_DOUBLE_EQ(at(s, s.objects.at("o2").attributes.at("red"), 3, 0, 0), 2.0);
  EXPECT_DOUBLE_EQ(at(s, s.root.opacity, 3, 0, 0), 18.0);               // max
  EXPECT_DOUBLE_EQ(at(s, s.root.opacity, -3, 0, 0), 32.0);
}

TEST(SceneOrder, DefaultRootIsUnionOfObjects) {
  Scene s = parseScene("t.cvg", "object a { opacity = x }\nobject b { opacity = y }\n");
  EXPECT_DOUBLE_EQ(at(s, s.root.opacity, 0.2, 0.7, 0), 0.7);
  EXPECT_DOUBLE_EQ(at(s, s.root.opacity, 0.9, 0.7, 0), 0.9);
  Scene one = parseScene("t.cvg", "object a { opacity = x  blue = 0.5 }");
  EXPECT_EQ(one.root.opacity, one.objects.at("a").opacity);
  EXPECT_TRUE(one.root.has("blue"));
}

TEST(SceneCvg, OperatorsAndTransforms) {
  Scene s = parseScene("t.cvg",
                       "object a { opacity = x }\n"
                       "object b { opacity = y }\n"
                       "object i = intersect(a, b, a)\n"
                       "object d = difference(a, b)\n"
                       "object s = scale(a, 2)\n"
                       "object s3 = scale(a, (2, 1, 1))\n"
                       "object r = rotate(a, 90, (0, 0, 1))\n"
                       "object t = translate(a, (1, 0, 0))\n"
                       "object c = param_choice > 0 ? a : b\n"
                       "param param_choice = 1\n");
  EXPECT_DOUBLE_EQ(at(s, s.objects.at("i").opacity, 0.2, 0.7, 0), 0.2);
  EXPECT_DOUBLE_EQ(at(s, s.objects.at("d").opacity, 0.9, 0.7, 0), 0.9 - 0.7);
  EXPECT_NEAR(at(s, s.objects.at("s").opacity, 1, 0, 0), 0.5, 1e-12);
  EXPECT_NEAR(at(s, s.objects.at("s3").opacity, 1, 0, 0), 0.5, 1e-12);
  // rotated by +90 degrees about z: the field at p is x of R^-1 p = y
  EXPECT_NEAR(at(s, s.objects.at("r").opacity, 0, 1, 0), 1.0, 1e-12);
  EXPECT_NEAR(at(s, s.objects.at("t").opacity, 1, 0, 0), 0.0, 1e-12);
  EXPECT_EQ(s.objects.at("c").opacity, s.objects.at("a").opacity);
}

TEST(SceneBlocks, CameraLightsRender) {
  Scene s = parseScene("t.cvg",
                       "param d = 3\n"
                       "object o { opacity = 1 }\n"
                       "camera { eye = (0, 0, d)  look_at = (0, 0, 0)  up = (0,1,0)  fov = 40 }\n"
                       "light directional { direction = (-1, -1, -1)  color = (1, 1, 1)  intensity = 2 }\n"
                       "light point { position = (2, 2, 2)  color = (1, 0.5, 1)  intensity = 1 }\n"
                       "render { sampling_distance = 0.01  step = 0.005  width = 320  height = 200\n"
                       "         spp = 4  background = (0.1, 0.2, 0.3)  bounds = (-1, -2, -3, 1, 2, 3) }\n");
  EXPECT_TRUE(s.camera.specified);
  EXPECT_EQ(s.camera.eye, Vec3(0, 0, 3));
  EXPECT_DOUBLE_EQ(s.camera.fov, 40);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].kind, Light::Kind::Directional);
  EXPECT_DOUBLE_EQ(s.lights[0].intensity, 2);
  EXPECT_EQ(s.lights[1].kind, Light::Kind::Point);
  EXPECT_EQ(s.lights[1].color, Vec3(1, 0.5, 1));
  EXPECT_DOUBLE_EQ(s.render.samplingDistance, 0.01);
  EXPECT_DOUBLE_EQ(s.render.step, 0.005);
  EXPECT_EQ(s.render.width, 320);
  EXPECT_EQ(s.render.height, 200);
  EXPECT_EQ(s.render.spp, 4);
  EXPECT_EQ(s.render.background, Vec3(0.1, 0.2, 0.3));
  EXPECT_TRUE(s.render.hasBounds);
  EXPECT_EQ(s.render.boundsMin, Vec3(-1, -2, -3));
  EXPECT_EQ(s.render.boundsMax, Vec3(1, 2, 3));

  Scene bare = parseScene("t.cvg", "object o { opacity = 1 }");
  EXPECT_FALSE(bare.camera.specified);
  EXPECT_TRUE(bare.lights.empty());
  EXPECT_FALSE(bare.render.hasBounds);
}

TEST(SceneInclude, RelativeToIncludingFile) {
  TempDir t;
  std::string top = t.write("scenes/main.cvg",
                            "include \"parts/blob.cvg\"\n"
                            "include \"common.cvg\"      # already included by blob.cvg: skipped\n"
                            "object o { opacity = F * k }\n");
  t.write("scenes/parts/blob.cvg", "include \"../common.cvg\"\nfield F = 2 * x\n");
  t.write("scenes/common.cvg", "param k = 3\n");
  Scene s = loadScene(top, {{"k", "4"}});
  EXPECT_EQ(s.path, top);
  ASSERT_EQ(s.files.size(), 3u);
  EXPECT_EQ(s.files[0], top);
  EXPECT_NE(s.files[1].find("blob.cvg"), std::string::npos);
  EXPECT_NE(s.files[2].find("common.cvg"), std::string::npos);
  EXPECT_DOUBLE_EQ(s.params.at("k"), 4.0);
  EXPECT_DOUBLE_EQ(at(s, s.root.opacity, 1, 0, 0), 8.0);
}

TEST(SceneInclude, ErrorsNameTheIncludedFile) {
  TempDir t;
  std::string top = t.write("main.cvg", "include \"bad.cvg\"\nobject o { opacity = 1 }\n");
  std::string bad = t.write("bad.cvg", "field F =\n");
  try {
    loadScene(top);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    ASSERT_TRUE(e.location().file);
    EXPECT_EQ(e.location().file->path, bad);
    EXPECT_EQ(e.location().line, 2);
    EXPECT_EQ(e.location().column, 1);
  }
}

TEST(SceneFig1a, LoadsAndMatchesThePaperFormulas) {
  Scene s = loadScene(fig1aPath());
  ASSERT_TRUE(s.objects.count("top"));
  ASSERT_TRUE(s.objects.count("bottom"));
  EXPECT_DOUBLE_EQ(s.params.at("a"), kA);
  EXPECT_TRUE(s.camera.specified);
  EXPECT_EQ(s.lights.size(), 1u);
  EXPECT_DOUBLE_EQ(s.render.samplingDistance, 0.01);
  EXPECT_TRUE(s.render.hasBounds);

  const SpatialObject& top = s.objects.at("top");
  const SpatialObject& bottom = s.objects.at("bottom");
  const double pts[][3] = {{0, 0, 0},       {-0.25, 0, 0},   {0.3, 0.11, -0.05},
                           {0.6, -0.21, 0.1}, {-0.7, 0.05, 0}, {0.1, 0.45, 0.2}};
  for (const auto& q : pts) {
    double x = q[0], y = q[1], z = q[2];
    EXPECT_NEAR(fieldAt(s, "F", x, y, z), paperF(x, y, z), 1e-12);
    EXPECT_NEAR(at(s, top.attributes.at("geometry"), x, y, z), paperF(x, y, z), 1e-12);
    EXPECT_NEAR(at(s, top.attributes.at("red"), x, y, z), paperR(x), 1e-12);
    EXPECT_NEAR(at(s, top.attributes.at("green"), x, y, z), paperG(x), 1e-12);
    EXPECT_NEAR(at(s, top.attributes.at("blue"), x, y, z), paperB(y), 1e-12);
    // the bottom object is the local one moved down by 1.1
    double by = y - 1.1;
    EXPECT_NEAR(at(s, bottom.attributes.at("geometry"), x, by, z), paperBottomGeo(x, y, z), 1e-9);
    EXPECT_NEAR(at(s, bottom.attributes.at("red"), x, by, z), paperR(x), 1e-9);
    EXPECT_NEAR(at(s, bottom.attributes.at("blue"), x, by, z), paperB(y), 1e-9);
  }
  // hand values: F(0,0,0) = 2 C(0.5) = 1; at a blob centre F = C(0) + C(1) = 1
  EXPECT_NEAR(fieldAt(s, "F", 0, 0, 0), 1.0, 1e-12);
  EXPECT_NEAR(fieldAt(s, "F", -0.25, 0, 0), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(at(s, top.opacity, 0, 0, 0), 0.0);  // F = 1 is no iso-level

  // a point on the F = 0.35 iso-surface, along +x (F falls from 1 at x = a to 0 at 0.75)
  double lo = 0.25, hi = 0.75;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (paperF(mid, 0, 0) > 0.35 ? lo : hi) = mid;
  }
  double xs = 0.5 * (lo + hi);
  EXPECT_NEAR(at(s, top.opacity, xs, 0, 0), 0.7, 1e-9);          // O = 2F
  EXPECT_NEAR(at(s, bottom.opacity, xs, -1.1, 0), 0.7, 1e-9);
  EXPECT_NEAR(at(s, s.root.opacity, xs, 0, 0), 0.7, 1e-9);
  EXPECT_NEAR(at(s, s.root.opacity, xs, -1.1, 0), 0.7, 1e-9);
  EXPECT_DOUBLE_EQ(at(s, bottom.opacity, xs, 0, 0), 0.0);
  // between the shells the opacity is 0 (F = 0.425 lies 0.075 from every level)
  lo = 0.25, hi = 0.75;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (paperF(mid, 0, 0) > 0.425 ? lo : hi) = mid;
  }
  EXPECT_DOUBLE_EQ(at(s, top.opacity, 0.5 * (lo + hi), 0, 0), 0.0);

  // --set a=0.3 moves the blobs
  Scene s2 = loadScene(fig1aPath(), {{"a", "0.3"}});
  EXPECT_DOUBLE_EQ(s2.params.at("a"), 0.3);
  EXPECT_NEAR(fieldAt(s2, "F", -0.3, 0, 0), 1.0, 1e-12);
}

TEST(ParserApi, ParseExpression) {
  auto file = std::make_shared<const SourceFile>("e", "1 + 2 * x ^ 2");
  ExprPtr e = parseExpression(file);
  ASSERT_EQ(e->kind, Expr::Kind::Binary);
  EXPECT_EQ(e->op, "+");
  EXPECT_EQ(e->args[1]->op, "*");
  EXPECT_EQ(e->args[1]->args[1]->op, "^");
  EXPECT_EQ(e->args[1]->opLoc.column, 7);
}
