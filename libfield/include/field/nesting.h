// Bounds on recursion over scene text: the parser and the elaborator recurse once per
// level of nesting (parentheses, calls, lists, unary operators, powers, fn inlining,
// declarations forcing declarations), so a generated or hostile scene could overflow the
// stack. Two bounds hold instead, each ending in a SceneError at the offending place:
//
//   - a fixed depth, kMaxNesting levels of syntax (parser) and kMaxElaboration levels
//     of elaboration: "expression nested deeper than 10000 levels" (the same in every
//     build but the sanitizer one, whose frames need smaller bounds);
//   - a backstop on the stack itself (stackLeft()), for builds whose frames are larger
//     than measured (sanitizers) or threads with small stacks.
//
// runOnDeepStack runs the scene front end on a thread whose stack (kDeepStackBytes,
// reserved, touched only as used) holds those depths; parseScene (and so loadScene) uses
// it. parseExpression (tests, tools) parses on the caller's stack, where the backstop
// holds. Long flat sequences (a + b + c + ..., 100 000 arguments, 100 000 statements) do
// not nest: the parser loops over them and the elaborator walks left-deep operator
// chains iteratively, so a sum of any number of terms costs no stack.
#pragma once
#include "field/diagnostics.h"

#include <cstddef>
#include <functional>

namespace field {

#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
// AddressSanitizer's frames are about ten times larger, and it cannot unwind an exception
// thrown from more than 64 MiB down a stack (google/sanitizers#189: false reports
// follow): smaller bounds, and a stack below that size.
constexpr int kMaxNesting = 2500;
constexpr int kMaxElaboration = 5000;
constexpr std::size_t kDeepStackBytes = std::size_t(56) << 20;
#else
constexpr int kMaxNesting = 10000;       // syntax: ( [ f( - ^ ?: inside one another
constexpr int kMaxElaboration = 20000;   // elaboration: nested evals, fn bodies, declarations
constexpr std::size_t kDeepStackBytes = std::size_t(1) << 30;  // 1 GiB, reserved lazily
#endif
constexpr std::size_t kStackReserve = std::size_t(256) << 10;  // kept free for the rest

// Runs fn on a thread with a kDeepStackBytes stack and rethrows whatever it throws. Where
// no such thread can be made (address space limits), runs fn on the calling thread.
void runOnDeepStack(const std::function<void()>& fn);

// Bytes of stack left below the caller on the current thread; SIZE_MAX when unknown.
std::size_t stackLeft();

// Counts one level of nesting for the life of the object. Throws SceneError(loc, ...)
// when the count passes `limit` or the stack has less than kStackReserve left; `what`
// names the nesting in the message ("expression", "elaboration").
class NestingGuard {
 public:
  NestingGuard(int& depth, int limit, const SourceLoc& loc, const char* what);
  ~NestingGuard() { --depth_; }
  NestingGuard(const NestingGuard&) = delete;
  NestingGuard& operator=(const NestingGuard&) = delete;

 private:
  int& depth_;
};

}  // namespace field
