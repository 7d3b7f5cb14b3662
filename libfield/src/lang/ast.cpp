// The AST's one piece of code: Expr's destructor, which frees a tree of any depth with a
// worklist instead of recursion (see ast.h).
#include "field/ast.h"

#include <utility>

namespace field {

Expr::~Expr() {
  std::vector<ExprPtr> todo = std::move(args);
  while (!todo.empty()) {
    ExprPtr e = std::move(todo.back());
    todo.pop_back();
    // The last owner of a node takes its children over before the node goes, so the node
    // is destroyed with no children left to recurse into.
    if (e.use_count() == 1) {
      auto& owned = const_cast<Expr&>(*e);
      for (ExprPtr& a : owned.args) todo.push_back(std::move(a));
      owned.args.clear();
    }
  }
}

}  // namespace field
