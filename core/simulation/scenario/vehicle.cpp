#include "core/simulation/scenario/vehicle.h"

#include <cmath>

namespace up::sim {

Pose center_pose(const Pose& rear_axle, const VehicleParameters& vehicle) {
  const double d = vehicle.rear_axle_to_center();
  return {rear_axle.x + d * std::cos(rear_axle.heading), rear_axle.y + d * std::sin(rear_axle.heading),
          rear_axle.heading};
}

Pose rear_axle_pose(const Pose& center, const VehicleParameters& vehicle) {
  const double d = vehicle.rear_axle_to_center();
  return {center.x - d * std::cos(center.heading), center.y - d * std::sin(center.heading), center.heading};
}

OrientedBox ego_box(const Pose& rear_axle, const VehicleParameters& vehicle) {
  return {center_pose(rear_axle, vehicle), vehicle.length(), vehicle.width};
}

}  // namespace up::sim
