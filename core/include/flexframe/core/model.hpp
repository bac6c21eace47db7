// flexframe/core/model.hpp — a set of components and the connections between their frames.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexframe/core/component.hpp"
#include "flexframe/core/errors.hpp"

namespace flexframe {

/// Components plus connect() statements. Build it, then hand it to assemble()
/// (flexframe/core/assembler.hpp). The Model owns its components, and every Dae assembled from it
/// shares that ownership: a Dae stays valid after its Model is gone. A Model cannot be copied
/// (its frames' connections name its own components); it can be moved.
class Model {
 public:
  /// Adds a component of type C constructed as C(name, args...).
  /// @throws ModelError if the name is empty, not an identifier, or already used.
  template <class C, class... Args>
  C& add(const std::string& name, Args&&... args) {
    check_new_name(name);
    auto c = std::make_unique<C>(name, std::forward<Args>(args)...);
    C& ref = *c;
    by_name_.emplace(name, c.get());
    components_->push_back(std::move(c));
    return ref;
  }

  /// Joins two frames: their potentials become identical, their flows sum to zero.
  /// @throws ModelError if a frame belongs to no component of this model, or a == b.
  void connect(const Frame& a, const Frame& b);

  Model() = default;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  Model(Model&&) = default;
  Model& operator=(Model&&) = default;

  const std::vector<std::unique_ptr<Component>>& components() const { return *components_; }
  /// Shared ownership of the components, which a Dae keeps so that it outlives the Model.
  std::shared_ptr<const void> share_components() const { return components_; }
  const std::vector<std::pair<const Frame*, const Frame*>>& connections() const {
    return connections_;
  }
  /// The component called `name`, or nullptr.
  Component* find(const std::string& name) const;

 private:
  void check_new_name(const std::string& name) const;
  using Components = std::vector<std::unique_ptr<Component>>;
  std::shared_ptr<Components> components_ = std::make_shared<Components>();
  std::map<std::string, Component*> by_name_;
  std::vector<std::pair<const Frame*, const Frame*>> connections_;
};

}  // namespace flexframe
