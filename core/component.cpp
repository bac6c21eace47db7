#include "flexframe/core/component.hpp"

#include <cmath>
#include <sstream>

#include "flexframe/core/errors.hpp"

namespace flexframe {

Frame::Frame(Component* owner, std::string name, bool optional)
    : owner_(owner),
      name_(std::move(name)),
      index_(static_cast<int>(owner->frames_.size())),
      optional_(optional) {
  owner->frames_.push_back(this);
}

std::string Frame::path() const {
  return owner_->name() + "." + name_;
}

Component::Component(std::string name) : name_(std::move(name)) {}

const std::vector<int>& Component::dense_equations() const {
  static const std::vector<int> kNone;
  return kNone;
}

void Component::prepare(bool root, const Vec3d& gravity, const std::vector<bool>& rate_frames) {
  vars_.clear();
  eqs_.clear();
  n_equations_ = 0;
  root_ = root;
  flow_rate_local_.assign(frames_.size(), -1);
  Declaration d(*this, gravity, root, rate_frames);
  declare(d);
}

int Component::flow_rate_local(const Frame& f) const {
  const auto i = static_cast<std::size_t>(f.local() / FrameLayout::size);
  return &f.owner() == this && i < flow_rate_local_.size() ? flow_rate_local_[i] : -1;
}

std::string variable_name(const std::string& component, const VarSpec& v) {
  const std::string name = component.empty() ? v.name : component + "." + v.name;
  if (v.der_order == 1) return "der(" + name + ")";
  if (v.der_order == 2) return "der(der(" + name + "))";
  return name;
}

std::string Component::local_name(int i) const {
  const int n_frame_vars = static_cast<int>(frames_.size()) * FrameLayout::size;
  if (i >= n_frame_vars) return variable_name("", vars_.at(i - n_frame_vars));
  return frame_variable_name(i);
}

std::string Component::full_name(int i) const {
  const int n_frame_vars = static_cast<int>(frames_.size()) * FrameLayout::size;
  if (i >= n_frame_vars) return variable_name(name_, vars_.at(i - n_frame_vars));
  return name_ + "." + frame_variable_name(i);
}

std::string Component::frame_variable_name(int i) const {
  static const char* kFields[] = {"r_0", "R.T", "v_0", "w", "a_0", "z", "f", "t"};
  static const int kStart[] = {0, 3, 12, 15, 18, 21, 24, 27, 30};
  const Frame& f = *frames_[i / FrameLayout::size];
  const int k = i % FrameLayout::size;
  int field = 0;
  while (kStart[field + 1] <= k) ++field;
  const int j = k - kStart[field];
  std::ostringstream s;
  s << f.name() << "." << kFields[field] << "[";
  if (field == 1)
    s << j / 3 + 1 << "," << j % 3 + 1;
  else
    s << j + 1;
  s << "]";
  return s.str();
}

std::string Component::equation_name(int i) const {
  for (const EqBlock& b : eqs_) {
    if (i >= b.offset && i < b.offset + b.count) {
      if (b.count == 1) return b.name;
      return b.name + "[" + std::to_string(i - b.offset + 1) + "]";
    }
  }
  return "equation " + std::to_string(i + 1);
}

Var Declaration::variable(const std::string& name, const std::string& unit, double start,
                          bool differential) {
  return Var{add_variable(name, unit, start, differential)};
}

int Declaration::add_variable(const std::string& name, const std::string& unit, double start,
                              bool differential) {
  // every start value comes from a parameter: one check here covers them all
  require(std::isfinite(start), c_, name, "start value must be finite", start);
  c_.vars_.push_back({name, unit, start, differential});
  return static_cast<int>(c_.frames_.size()) * FrameLayout::size +
         static_cast<int>(c_.vars_.size()) - 1;
}

bool Declaration::wants_flow_rates(const Frame& f) const {
  const auto i = static_cast<std::size_t>(f.local() / FrameLayout::size);
  return &f.owner() == &c_ && i < rate_frames_.size() && rate_frames_[i];
}

int Declaration::flow_rates(const Frame& f) {
  int first = -1;
  for (int order = 1; order <= 2; ++order)
    for (const char* flow : {"f", "t"})
      for (int k = 1; k <= 3; ++k) {
        const int l = add_variable(
            f.name() + "." + flow + "[" + std::to_string(k) + "]",
            flow[0] == 'f' ? (order == 1 ? "N/s" : "N/s2") : (order == 1 ? "N.m/s" : "N.m/s2"), 0.0,
            false);
        c_.vars_.back().der_order = order;
        if (first < 0) first = l;
      }
  if (wants_flow_rates(f)) c_.flow_rate_local_[f.local() / FrameLayout::size] = first;
  return first;
}

Eqs Declaration::equations(const std::string& name, int count, EqKind kind, EqLevel level) {
  Eqs e{c_.n_equations_, count};
  c_.eqs_.push_back({name, c_.n_equations_, count, kind, level});
  c_.n_equations_ += count;
  return e;
}

void require(bool ok, const Component& c, const std::string& param, const std::string& what,
             double value) {
  if (ok) return;
  std::ostringstream s;
  s << c.name() << "." << param << ": " << what << " (" << value << ")";
  throw ParameterError(s.str());
}

}  // namespace flexframe
