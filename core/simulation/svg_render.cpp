#include "core/simulation/svg_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace up::sim {
namespace {

// World -> picture: x right, y up, `scale` pixels per metre, around a window of the run.
struct View {
  double min_x, max_y, scale;
  double px(double x) const { return (x - min_x) * scale; }
  double py(double y) const { return (max_y - y) * scale; }
};

std::string points(const View& v, const std::vector<Vec2>& pts) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed;
  for (const Vec2& p : pts) out << v.px(p.x) << ',' << v.py(p.y) << ' ';
  return out.str();
}

void polygon(std::ostringstream& svg, const View& v, const std::vector<Vec2>& pts, const std::string& style) {
  svg << "<polygon points=\"" << points(v, pts) << "\" style=\"" << style << "\"/>\n";
}
void polyline(std::ostringstream& svg, const View& v, const std::vector<Vec2>& pts, const std::string& style) {
  svg << "<polyline points=\"" << points(v, pts) << "\" style=\"fill:none;" << style << "\"/>\n";
}
std::vector<Vec2> corners(const OrientedBox& box) {
  const auto c = box.corners();
  return {c.begin(), c.end()};
}

}  // namespace

std::string render_svg(const Scenario& scenario, const std::vector<RenderedRun>& runs,
                       const VehicleParameters& vehicle) {
  // Window: the expert's and the runs' paths, padded by 30 m.
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  const auto grow = [&](Vec2 p) {
    lo_x = std::min(lo_x, p.x);
    hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y);
    hi_y = std::max(hi_y, p.y);
  };
  for (int f = scenario.start_frame(); f <= scenario.end_frame(); ++f)
    grow(scenario.expert[static_cast<size_t>(f)].rear_axle.position());
  for (const RenderedRun& run : runs)
    for (const SimulationFrame& frame : run.log->frames) grow(frame.ego.rear_axle.position());
  const double pad = 30.0;
  const View view{lo_x - pad, hi_y + pad, 4.0};
  const double width = (hi_x - lo_x + 2 * pad) * view.scale, height = (hi_y - lo_y + 2 * pad) * view.scale;

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << static_cast<int>(width) << "\" height=\""
      << static_cast<int>(height) << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"#f4f4f4\"/>\n";
  svg << "<title>" << scenario.name << "</title>\n";
  for (const Lane& lane : scenario.map.lanes()) {
    const Polyline left = lane.baseline.offset(0.5 * lane.width), right = lane.baseline.offset(-0.5 * lane.width);
    std::vector<Vec2> strip = left.points();
    strip.insert(strip.end(), right.points().rbegin(), right.points().rend());
    polygon(svg, view, strip, "fill:#d9d9d9;stroke:none");
  }
  for (const Lane& lane : scenario.map.lanes())
    polyline(svg, view, lane.baseline.points(), "stroke:#ffffff;stroke-width:1");
  for (const Crosswalk& c : scenario.map.crosswalks()) polygon(svg, view, c.outline, "fill:#ffffff;opacity:0.6");
  std::vector<Vec2> expert;
  for (int f = scenario.start_frame(); f <= scenario.end_frame(); ++f)
    expert.push_back(scenario.expert[static_cast<size_t>(f)].rear_axle.position());
  polyline(svg, view, expert, "stroke:#2ca02c;stroke-width:2;stroke-dasharray:6,4");
  // Agents at t0 with their logged trails.
  for (const AgentTrack& agent : scenario.agents) {
    std::vector<Vec2> trail;
    for (int f = scenario.start_frame(); f <= scenario.end_frame(); ++f)
      if (agent.states[static_cast<size_t>(f)].present)
        trail.push_back(agent.states[static_cast<size_t>(f)].box.center.position());
    if (trail.size() > 1) polyline(svg, view, trail, "stroke:#1f77b4;stroke-width:1;opacity:0.5");
    const AgentState& t0 = agent.states[static_cast<size_t>(scenario.start_frame())];
    if (t0.present)
      polygon(svg, view, corners(t0.box), agent.type == AgentType::kPedestrian ? "fill:#ff7f0e" : "fill:#1f77b4");
  }
  int legend_y = 20;
  for (const RenderedRun& run : runs) {
    std::vector<Vec2> path;
    for (const SimulationFrame& frame : run.log->frames) path.push_back(frame.ego.rear_axle.position());
    polyline(svg, view, path, "stroke:" + run.colour + ";stroke-width:2.5");
    for (size_t k = 0; k < run.log->frames.size(); k += 10)
      polygon(svg, view, corners(ego_box(run.log->frames[k].ego.rear_axle, vehicle)),
              "fill:none;stroke:" + run.colour + ";stroke-width:1");
    for (size_t k = 0; k < run.log->plans.size(); k += 10) {
      std::vector<Vec2> plan;
      for (const Pose& p : run.log->plans[k].poses) plan.push_back(p.position());
      polyline(svg, view, plan, "stroke:" + run.colour + ";stroke-width:1;opacity:0.45");
    }
    svg << "<text x=\"10\" y=\"" << legend_y << "\" fill=\"" << run.colour
        << "\" font-family=\"sans-serif\" font-size=\"14\">" << run.label << "</text>\n";
    legend_y += 18;
  }
  svg << "<text x=\"10\" y=\"" << legend_y
      << "\" fill=\"#2ca02c\" font-family=\"sans-serif\" font-size=\"14\">expert (log)</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace up::sim
