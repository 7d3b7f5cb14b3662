#include "field/ops.h"

#include <cstddef>

namespace field {

namespace {
const OpInfo kOps[] = {
#define FIELD_OP_INFO(name, arity, comm) {#name, arity, comm},
    FIELD_OPS(FIELD_OP_INFO)
#undef FIELD_OP_INFO
};
static_assert(sizeof(kOps) / sizeof(kOps[0]) == static_cast<size_t>(Op::Count),
              "op table out of sync with enum Op");
}  // namespace

const OpInfo& opInfo(Op op) { return kOps[static_cast<int>(op)]; }

}  // namespace field
