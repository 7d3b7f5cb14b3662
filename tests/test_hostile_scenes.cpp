// Scenes a generator or a hostile user writes: deep nesting, very long sums, argument
// lists and statement lists, huge names and lines, includes of what is not a scene file.
// Each either works, with the right value, or fails with a SceneError at the right
// place; none may overflow the stack or run for long (issue 15).
#include "field/lexer.h"
#include "field/nesting.h"
#include "field/parser.h"
#include "field/scene.h"

#include <gtest/gtest.h>

#include "support/scene_errors.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

using namespace field;

namespace {

using testsupport::expectError;

std::string repeat(const std::string& s, int n) {
  std::string r;
  r.reserve(s.size() * size_t(n));
  for (int i = 0; i < n; ++i) r += s;
  return r;
}

double fieldAt(const Scene& s, const std::string& name, double x) {
  return s.dag->evalReference(s.fields.at(name), x, 0, 0);
}

const char* kTail = "object o { opacity = 0.5 }\n";

}  // namespace

// One level of parentheses is one level of nesting: kMaxNesting of them elaborate, one
// more is refused at the innermost '(' that passes the bound.
TEST(HostileScenes, NestedParenthesesUpToTheBound) {
  int n = kMaxNesting - 1;  // the field's expression itself is one level
  Scene s = parseScene("t.cvg", "field f = " + repeat("(", n) + "x + 1" + repeat(")", n) + "\n" + kTail);
  EXPECT_DOUBLE_EQ(fieldAt(s, "f", 2), 3);

  n = kMaxNesting;
  SceneError e = expectError("field f = " + repeat("(", n) + "x" + repeat(")", n) + "\n" + kTail);
  EXPECT_EQ(e.location().line, 1);
  EXPECT_EQ(e.location().column, 11 + kMaxNesting) << e.what();  // the "x" inside them
  EXPECT_NE(e.message().find("expression nested deeper than " + std::to_string(kMaxNesting) +
                             " levels"),
            std::string::npos)
      << e.message();
}

TEST(HostileScenes, DeepCallsListsPowersAndPrefixesAreRefusedCleanly) {
  int n = 100000;
  for (const std::string& text :
       {"field f = " + repeat("abs(", n) + "x" + repeat(")", n),
        "param q = " + repeat("[", n) + "1" + repeat("]", n),
        "field f = " + repeat("x^", n) + "x", "field f = " + repeat("-", n) + "x",
        "field f = " + repeat("x > 0 ? 1 : ", n) + "0"}) {
    SceneError e = expectError(text + "\n" + kTail);
    EXPECT_EQ(e.location().line, 1) << e.what();
    EXPECT_NE(e.message().find("nested deeper than"), std::string::npos) << e.message();
  }
  // below the bound, the same shapes elaborate to the right values
  n = kMaxNesting / 2;
  Scene s = parseScene("t.cvg", "field a = " + repeat("abs(", n) + "-x" + repeat(")", n) +
                                    "\nfield b = " + repeat("-", 2 * n - 10) + "x" +
                                    "\nfield c = " + repeat("1^", n) + "x\n" + kTail);
  EXPECT_DOUBLE_EQ(fieldAt(s, "a", 2), 2);
  EXPECT_DOUBLE_EQ(fieldAt(s, "b", 2), 2);
  EXPECT_DOUBLE_EQ(fieldAt(s, "c", 2), 1);
}

// A sum is as long as the scene wants: the parser loops, the elaborator walks the left
// spine, the AST is freed without recursion. 200 000 terms, so every recursive pass
// would overflow an 8 MiB stack many times over.
TEST(HostileScenes, SumOfTwoHundredThousandTerms) {
  const int n = 200000;
  std::string sum = "field f = x";
  for (int i = 0; i < n; ++i) sum += i % 2 ? " + x * 0.5" : " - x * 0.25";
  Scene s = parseScene("t.cvg", sum + "\n" + kTail);
  // x (1 + n/2 * 0.5 - n/2 * 0.25) = x (1 + n/8)
  EXPECT_NEAR(fieldAt(s, "f", 1), 1 + n / 8.0, 1e-6 * n);
}

// The AST of a long sum is a left-deep chain; freeing it on an ordinary 8 MiB stack
// (here: the test's own thread, no deep-stack thread) must not recurse.
TEST(HostileScenes, DeepAstIsFreedWithoutRecursion) {
  std::string text = "x";
  for (int i = 0; i < 300000; ++i) text += " + x";
  auto file = std::make_shared<const SourceFile>("e.cvg", text);
  ExprPtr e = parseExpression(file);
  int depth = 0;
  for (const Expr* p = e.get(); p->kind == Expr::Kind::Binary; p = p->args[0].get()) ++depth;
  EXPECT_EQ(depth, 300000);
  e.reset();
}

TEST(HostileScenes, LongFlatListsAndManyStatements) {
  const int n = 100000;
  std::string args;
  for (int i = 0; i < n; ++i) args += (i ? "," : "") + std::to_string(i % 7) + " * x";
  std::string text = "field m = max(" + args + ")\n";
  for (int i = 0; i < n; ++i) text += "field g" + std::to_string(i) + " = " + (i ? "g" + std::to_string(i - 1) : "x") + " + 1\n";
  Scene s = parseScene("t.cvg", text + kTail);
  EXPECT_DOUBLE_EQ(fieldAt(s, "m", 2), 12);
  EXPECT_DOUBLE_EQ(fieldAt(s, "g" + std::to_string(n - 1), 0), n);

  // no scene statement: the root is the union of 100 000 objects
  std::string objs;
  for (int i = 0; i < n; ++i) objs += "object o" + std::to_string(i) + " { opacity = " + (i == n - 1 ? "0.75" : "0") + " }\n";
  Scene u = parseScene("u.cvg", objs);
  EXPECT_DOUBLE_EQ(u.dag->evalReference(u.root.opacity, 0, 0, 0), 0.75);
}

// fns are inlined: a chain of fns nests the elaboration, bounded by kMaxElaboration.
TEST(HostileScenes, ChainedFnsAreBounded) {
  auto chain = [](int n) {
    std::string t = "fn g0(a) = a + 1\n";
    for (int i = 1; i < n; ++i) t += "fn g" + std::to_string(i) + "(a) = g" + std::to_string(i - 1) + "(a)\n";
    return t + "field f = g" + std::to_string(n - 1) + "(x)\n" + kTail;
  };
  Scene s = parseScene("t.cvg", chain(kMaxElaboration / 10));
  EXPECT_DOUBLE_EQ(fieldAt(s, "f", 1), 2);
  SceneError e = expectError(chain(2 * kMaxElaboration + 10000));
  // the fixed bound, or (sanitizer builds, whose frames are larger) the stack backstop
  bool bounded = e.message().find("elaboration nested deeper than " +
                                  std::to_string(kMaxElaboration) + " levels") != std::string::npos ||
                 e.message().find("elaboration nested too deeply for the stack") != std::string::npos;
  EXPECT_TRUE(bounded) << e.message();
  EXPECT_GT(e.location().line, 1);
}

// A huge name is refused by the lexer; the message quotes only its start, and the source
// excerpt under it is a window around the column, not the megabyte line.
TEST(HostileScenes, HugeIdentifierAndLongLine) {
  std::string big(1 << 20, 'q');
  SceneError e = expectError("field f = 1 + " + big + "\n" + kTail);
  EXPECT_EQ(e.location().column, 15);
  EXPECT_NE(e.message().find("is 1048576 characters long (at most 1024)"), std::string::npos);
  EXPECT_LT(std::string(e.what()).size(), 600u) << e.what();

  // a long line with an error in its middle: the caret still points at the culprit
  std::string pad = repeat("x + ", 5000);
  SceneError m = expectError("field f = " + pad + "$ + x\n" + kTail);
  std::string what = m.what();
  EXPECT_LT(what.size(), 600u) << what;
  size_t line2 = what.find('\n') + 1, line3 = what.find('\n', line2) + 1;
  std::string src = what.substr(line2, line3 - line2), caret = what.substr(line3);
  size_t col = caret.find('^');
  ASSERT_NE(col, std::string::npos) << what;
  EXPECT_EQ(src[col], '$') << what;

  // names at the bound are fine; a near miss of a long name is still suggested
  std::string ok(kMaxIdentifier, 'k');
  Scene s = parseScene("t.cvg", "field " + ok + " = x\nfield g = " + ok + " * 2\n" + kTail);
  EXPECT_DOUBLE_EQ(fieldAt(s, "g", 1), 2);
  SceneError near = expectError("field " + ok + " = x\nfield g = " + ok.substr(1) + "\n" + kTail);
  EXPECT_NE(near.message().find("did you mean"), std::string::npos) << near.message();
}

TEST(HostileScenes, IncludesOfWhatIsNotASceneFile) {
  char tmpl[] = "/tmp/fieldvol_hostile_XXXXXX";
  ASSERT_TRUE(mkdtemp(tmpl));
  std::filesystem::path dir(tmpl);
  std::string fifo = (dir / "pipe.cvg").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::filesystem::create_directory(dir / "sub.cvg");
  struct Case {
    std::string target, message;
  } cases[] = {{"/dev/zero", "it is not a regular file"},
               {fifo, "it is not a regular file"},
               {(dir / "sub.cvg").string(), "it is a directory"}};
  for (const Case& c : cases) {
    SceneError e = expectError(std::string(kTail) + "include \"" + c.target + "\"\n");
    EXPECT_EQ(e.location().line, 2);
    EXPECT_NE(e.message().find("cannot read included file '" + c.target + "': " + c.message),
              std::string::npos)
        << e.message();
  }
  // the scene file itself, the same checks
  try {
    loadScene(fifo);
    ADD_FAILURE() << "a FIFO loaded as a scene";
  } catch (const SceneError& e) {
    EXPECT_NE(e.message().find("is not a regular file"), std::string::npos) << e.message();
  }
  // an include chain deeper than 100 files
  for (int i = 0; i < 120; ++i)
    std::ofstream(dir / ("c" + std::to_string(i) + ".cvg"))
        << "include \"c" << i + 1 << ".cvg\"\n";
  std::ofstream(dir / "c120.cvg") << kTail;
  try {
    loadScene((dir / "c0.cvg").string());
    ADD_FAILURE() << "120 nested includes loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(e.message().find("includes nested deeper than 100 files"), std::string::npos)
        << e.message();
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

// The stack backstop: on a thread with little stack left, a nesting far below the fixed
// bound fails with a SceneError instead of overflowing.
TEST(HostileScenes, StackBackstopOnASmallStack) {
  EXPECT_NE(stackLeft(), SIZE_MAX);
  EXPECT_GT(stackLeft(), kStackReserve);
  int depth = 0;
  std::function<void(int)> dive = [&](int left) {
    NestingGuard g(depth, 1 << 30, SourceLoc{}, "test");
    volatile char pad[4096];
    pad[0] = 1;
    if (left > 0) dive(left - 1);
    (void)pad[0];
  };
  // 8 MiB main stack (or whatever runs the test): 1 M levels of 4 KiB cannot fit
  try {
    dive(1 << 20);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(e.message().find("nested too deeply for the stack"), std::string::npos)
        << e.message();
  }
  EXPECT_EQ(depth, 0);
}
