// Grid selectors NAME, NAME#K, #K (grid_select.h).
#include "fileio/grid_select.h"

#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fileio {

namespace {

// Parses the K of "NAME#K" / "#K"; false when `s` has no '#'.
bool splitSelector(const std::string& s, std::string& name, std::size_t& k) {
  std::size_t hash = s.rfind('#');
  if (hash == std::string::npos) return false;
  name = s.substr(0, hash);
  std::string digits = s.substr(hash + 1);
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("grid selector '" + s +
                             "': expected NAME, NAME#K or #K with K a count from 0");
  k = std::size_t(std::stoul(digits));
  return true;
}

}  // namespace

std::string gridLabel(const openvdb::GridPtrVec& grids, std::size_t index) {
  const std::string& name = grids[index]->getName();
  std::size_t before = 0, total = 0;
  for (std::size_t i = 0; i < grids.size(); ++i)
    if (grids[i]->getName() == name) {
      ++total;
      if (i < index) ++before;
    }
  return total > 1 && before > 0 ? name + "#" + std::to_string(before) : name;
}

std::string gridList(const openvdb::GridPtrVec& grids) {
  std::ostringstream s;
  for (std::size_t i = 0; i < grids.size(); ++i) {
    if (i) s << ", ";
    s << "'" << gridLabel(grids, i) << "' (" << grids[i]->valueType() << ")";
  }
  return grids.empty() ? std::string("none") : s.str();
}

bool isIndexedSelector(const std::string& selector) {
  return selector.find('#') != std::string::npos;
}

std::size_t findGrid(const openvdb::GridPtrVec& grids, const std::string& selector) {
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::string name;
  std::size_t k = 0;
  if (!splitSelector(selector, name, k)) {
    name = selector;
  } else if (name.empty()) {
    return k < grids.size() ? k : kNone;
  }
  std::size_t seen = 0;
  for (std::size_t i = 0; i < grids.size(); ++i)
    if (grids[i]->getName() == name && seen++ == k) return i;
  return kNone;
}

openvdb::GridBase::Ptr selectGrid(const openvdb::GridPtrVec& grids, const std::string& selector,
                                  const std::string& path) {
  std::size_t i = findGrid(grids, selector);
  if (i == std::numeric_limits<std::size_t>::max())
    throw std::runtime_error("'" + path + "': no grid '" + selector + "'; the file has " +
                             gridList(grids));
  return grids[i];
}

}  // namespace fileio
