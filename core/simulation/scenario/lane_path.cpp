#include "core/simulation/scenario/lane_path.h"

#include <algorithm>
#include <stdexcept>

namespace up::sim {

LanePath::LanePath(const RoadMap& map, std::vector<int> lanes) : lanes_(std::move(lanes)) {
  if (lanes_.empty()) throw std::invalid_argument("LanePath: no lanes");
  std::vector<Vec2> points;
  double length = 0.0;  // arc length of `points` so far
  for (int id : lanes_) {
    const Polyline& baseline = map.lane(id).baseline;
    for (size_t i = 0; i < baseline.points().size(); ++i) {
      const Vec2 p = baseline.points()[i];
      const double step = points.empty() ? 0.0 : norm(p - points.back());
      if (i == 0) starts_.push_back(length + step);
      if (points.empty() || step > 1e-6) {
        points.push_back(p);
        length += step;
      }
    }
  }
  path_ = Polyline(std::move(points));
}

size_t LanePath::lane_index_at(double s) const {
  const auto it = std::upper_bound(starts_.begin(), starts_.end(), s);
  return static_cast<size_t>(std::max<std::ptrdiff_t>(it - starts_.begin() - 1, 0));
}

}  // namespace up::sim
