#include "flexframe/core/model.hpp"

#include <cctype>

namespace flexframe {

void Model::check_new_name(const std::string& name) const {
  bool ok = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
  for (char ch : name) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
  if (!ok)
    throw ModelError("'" + name +
                     "': not a valid component name; use letters, digits and '_', starting with a "
                     "letter");
  if (find(name)) throw ModelError(name + ": a component of this name already exists");
}

Component* Model::find(const std::string& name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : it->second;
}

void Model::connect(const Frame& a, const Frame& b) {
  for (const Frame* f : {&a, &b}) {
    if (find(f->owner().name()) != &f->owner())
      throw ModelError("connect(" + a.path() + ", " + b.path() + "): " + f->path() +
                       " belongs to a component that is not in this model");
  }
  if (&a == &b)
    throw ModelError("connect(" + a.path() + ", " + b.path() +
                     "): a frame cannot be connected to itself");
  connections_.emplace_back(&a, &b);
}

}  // namespace flexframe
