// Recursive-descent parser for .cvg files (grammar in docs/scene-language.md).
#pragma once
#include "field/ast.h"

#include <memory>

namespace field {

// The statement keywords; they cannot be used as declared names.
bool isKeyword(const std::string& name);

// Lexes and parses one file (includes are resolved later, by the scene builder).
// Throws SceneError at the offending token: "expected X, found Y".
SourceUnit parseSourceUnit(const std::shared_ptr<const SourceFile>& file);

// Parses a single expression filling the whole file (used for tests and tools).
ExprPtr parseExpression(const std::shared_ptr<const SourceFile>& file);

}  // namespace field
