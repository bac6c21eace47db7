#include "flexframe/components/forces.hpp"

namespace flexframe {

template <>
const char* WorldForce::type() const {
  return "WorldForce";
}
template <>
const char* WorldTorque::type() const {
  return "WorldTorque";
}
template <>
const char* FrameForce::type() const {
  return "FrameForce";
}
template <>
const char* FrameTorque::type() const {
  return "FrameTorque";
}

}  // namespace flexframe
