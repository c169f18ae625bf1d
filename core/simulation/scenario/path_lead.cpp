#include "core/simulation/scenario/path_lead.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace up::sim {

std::vector<CorridorHit> corridor_hits(const Polyline& path, double s_low, double s_high, double half_width,
                                       const std::vector<PathObstacle>& obstacles) {
  std::vector<CorridorHit> hits;
  for (const PathObstacle& obstacle : obstacles) {
    const Vec2 c = obstacle.box.center.position();
    const double reach = 0.5 * std::hypot(obstacle.box.length, obstacle.box.width);
    const Polyline::Projection centre = path.project(c, s_low - reach, s_high + reach);
    if (centre.distance > half_width + reach + 1.0) continue;  // cannot touch the corridor
    double min_s = std::numeric_limits<double>::infinity();
    double min_lateral = std::numeric_limits<double>::infinity();
    int left = 0, right = 0;
    for (const Vec2& corner : obstacle.box.corners()) {
      const Polyline::Projection p = path.project(corner, s_low - reach, s_high + reach);
      min_s = std::min(min_s, p.s);
      min_lateral = std::min(min_lateral, std::abs(p.lateral));
      (p.lateral >= 0.0 ? left : right)++;
    }
    const bool in_corridor = min_lateral <= half_width || (left > 0 && right > 0);
    if (!in_corridor || min_s > s_high) continue;
    const Pose at = path.pose_at(centre.s);
    hits.push_back({min_s, centre.s,
                    obstacle.velocity.x * std::cos(at.heading) + obstacle.velocity.y * std::sin(at.heading),
                    obstacle.id});
  }
  return hits;
}

Lead nearest_ahead(const std::vector<CorridorHit>& hits, double front_s) {
  Lead lead;
  lead.gap = std::numeric_limits<double>::infinity();
  for (const CorridorHit& hit : hits) {
    if (hit.centre_s <= front_s) continue;
    const double gap = std::max(0.0, hit.min_s - front_s);
    if (gap < lead.gap) lead = {true, gap, hit.velocity, hit.id};
  }
  return lead;
}

Lead find_lead(const Corridor& corridor, const std::vector<PathObstacle>& obstacles) {
  const double s_high = corridor.front_s + corridor.lookahead;
  return nearest_ahead(corridor_hits(*corridor.path, corridor.front_s, s_high, corridor.half_width, obstacles),
                       corridor.front_s);
}

OrientedBox stop_line_box(const Polyline& path, double s, double width) {
  const Pose p = path.pose_at(s);
  return {{p.x + 0.25 * std::cos(p.heading), p.y + 0.25 * std::sin(p.heading), p.heading}, 0.5, width};
}

}  // namespace up::sim
