#include "render/npr.h"

#include "field/program.h"

#include <unordered_map>

namespace render {

std::shared_ptr<const NprProgram> NprProgram::compile(field::Scene& scene, const dvec3& origin) {
  if (!scene.npr.enabled) return nullptr;
  field::Dag& d = *scene.dag;
  auto prog = std::make_shared<NprProgram>();
  field::NodeId px = d.add(d.x(), d.constant(origin.x));
  field::NodeId py = d.add(d.y(), d.constant(origin.y));
  field::NodeId pz = d.add(d.z(), d.constant(origin.z));
  std::unordered_map<field::NodeId, field::NodeId> memo;
  const field::NodeId roots[4] = {scene.npr.opacity, scene.npr.red, scene.npr.green, scene.npr.blue};
  for (int k = 0; k < 4; ++k) {
    field::NodeId r = d.substitute(roots[k], px, py, pz, memo);
    prog->tape[k] = field::Tape::compile(field::Program::compile(d, r));
  }
  return prog;
}

}  // namespace render
