#include "field/region_programs.h"

namespace field {

RegionPrograms::RegionPrograms(const Program& program, const Box& box, int depth)
    : box_(box), depth_(depth < 0 ? 0 : depth) {
  nodes_.push_back({std::make_shared<const Region>(program), -1});
  IntervalEvaluator ie(program);
  build(0, box_, 0, ie);
  if (leaves_) meanLeafSize_ /= double(leaves_);
}

void RegionPrograms::build(int32_t node, const Box& b, int level, IntervalEvaluator& ie) {
  const Program& parent = nodes_[node].region->program;
  ie.bind(parent);
  const Interval r = ie.eval(b);
  if (ie.decided() > 0) {
    Program s = ie.shortened();
    if (s.size() * 10 < parent.size() * 9)
      nodes_[node].region = std::make_shared<const Region>(std::move(s));
  }
  const Program& own = nodes_[node].region->program;
  if (level == depth_ || !(r.hi > 0) || own.isConstant()) {
    meanLeafSize_ += double(own.size());
    ++leaves_;
    return;
  }
  const int32_t first = int32_t(nodes_.size());
  nodes_[node].firstChild = first;
  for (int i = 0; i < 8; ++i) nodes_.push_back({nodes_[node].region, -1});
  for (int i = 0; i < 8; ++i) {
    Box c;
    for (int a = 0; a < 3; ++a) {
      const double m = 0.5 * (b.lo[a] + b.hi[a]);
      const bool hi = (i >> a) & 1;
      c.lo[a] = hi ? m : b.lo[a];
      c.hi[a] = hi ? b.hi[a] : m;
    }
    build(first + i, c, level + 1, ie);
  }
}

const RegionPrograms::Region& RegionPrograms::find(const Box& b) const {
  for (int a = 0; a < 3; ++a)
    if (!(b.lo[a] >= box_.lo[a] && b.hi[a] <= box_.hi[a])) return *nodes_[0].region;
  Box n = box_;
  int32_t node = 0;
  while (nodes_[node].firstChild >= 0) {
    int child = 0;
    for (int a = 0; a < 3; ++a) {
      const double m = 0.5 * (n.lo[a] + n.hi[a]);
      if (b.lo[a] >= m) {
        child |= 1 << a;
        n.lo[a] = m;
      } else if (b.hi[a] <= m) {
        n.hi[a] = m;
      } else {
        return *nodes_[node].region;  // straddles the node's midplane
      }
    }
    node = nodes_[node].firstChild + child;
  }
  return *nodes_[node].region;
}

const RegionPrograms::Region& RegionPrograms::at(float x, float y, float z) const {
  const double p[3] = {x, y, z};
  return find(Box{{p[0], p[1], p[2]}, {p[0], p[1], p[2]}});
}

}  // namespace field
