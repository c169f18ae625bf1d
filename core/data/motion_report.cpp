#include "core/data/motion_report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace up {
namespace {

std::string percent(double share) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * share);
  return buf;
}

std::string fixed(double value, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

int rank_of(const MotionStatistics& s, MotionType from, MotionType to) {
  const auto top = s.top_transitions(kTopTransitions);
  for (size_t i = 0; i < top.size(); ++i)
    if (top[i].from == from && top[i].to == to) return static_cast<int>(i) + 1;
  return 0;
}

constexpr const char* kBarColors[kMotionTypes] = {"#7f7f7f", "#1f77b4", "#2ca02c", "#d62728"};

}  // namespace

std::string motion_report_markdown(std::span<const MotionStatistics> datasets, const MotionThresholds& t) {
  std::ostringstream md;
  md << "# Motion-type analysis\n\nThresholds: stationary if mean speed < " << t.stationary_speed
     << " m/s; a turn if |net heading change| > " << t.turn_heading << " rad, or |mean yaw rate| > " << t.turn_yaw_rate
     << " rad/s with |mean curvature| > " << t.turn_curvature << " 1/m (same sign). Step 0.1 s.\n\n";
  md << "## History motion types (Fig. 1)\n\n| dataset | pairs |";
  for (MotionType m : kAllMotionTypes) md << ' ' << motion_type_name(m) << " |";
  md << "\n|---|---:|";
  for (int i = 0; i < kMotionTypes; ++i) md << "---:|";
  md << "\n";
  for (const MotionStatistics& s : datasets) {
    md << "| " << s.dataset << " | " << s.pairs << " |";
    for (MotionType m : kAllMotionTypes)
      md << ' ' << s.history[static_cast<size_t>(m)] << " (" << percent(s.history_share(m)) << ") |";
    md << "\n";
  }
  for (const MotionStatistics& s : datasets) {
    md << "\n## " << s.dataset << ": history → future transitions (Fig. 2)\n\n| history \\ future |";
    for (MotionType m : kAllMotionTypes) md << ' ' << motion_type_name(m) << " |";
    md << "\n|---|";
    for (int i = 0; i < kMotionTypes; ++i) md << "---:|";
    md << "\n";
    for (MotionType from : kAllMotionTypes) {
      md << "| " << motion_type_name(from) << " |";
      for (MotionType to : kAllMotionTypes)
        md << ' ' << s.transitions[static_cast<size_t>(from)][static_cast<size_t>(to)] << " |";
      md << "\n";
    }
    md << "\nTop " << kTopTransitions << " transitions cover " << percent(s.top_share(kTopTransitions)) << " of "
       << s.pairs << " pairs:\n\n| rank | transition | pairs | share |\n|---:|---|---:|---:|\n";
    int rank = 1;
    for (const MotionTransition& tr : s.top_transitions(kTopTransitions))
      md << "| " << rank++ << " | " << motion_type_name(tr.from) << " → " << motion_type_name(tr.to) << " | "
         << tr.count << " | " << percent(tr.share) << " |\n";
  }
  return md.str();
}

std::string motion_distribution_csv(std::span<const MotionStatistics> datasets) {
  std::ostringstream csv;
  csv << "dataset,part,type,count,share\n";
  for (const MotionStatistics& s : datasets)
    for (const char* part : {"history", "future"})
      for (MotionType m : kAllMotionTypes) {
        const int64_t count = (part[0] == 'h' ? s.history : s.future)[static_cast<size_t>(m)];
        csv << s.dataset << ',' << part << ',' << motion_type_name(m) << ',' << count << ','
            << fixed(s.pairs ? static_cast<double>(count) / static_cast<double>(s.pairs) : 0.0, 6) << '\n';
      }
  return csv.str();
}

std::string motion_transitions_csv(std::span<const MotionStatistics> datasets) {
  std::ostringstream csv;
  csv << "dataset,from,to,count,share,rank\n";
  for (const MotionStatistics& s : datasets)
    for (MotionType from : kAllMotionTypes)
      for (MotionType to : kAllMotionTypes) {
        const int64_t count = s.transitions[static_cast<size_t>(from)][static_cast<size_t>(to)];
        csv << s.dataset << ',' << motion_type_name(from) << ',' << motion_type_name(to) << ',' << count << ','
            << fixed(s.pairs ? static_cast<double>(count) / static_cast<double>(s.pairs) : 0.0, 6) << ','
            << rank_of(s, from, to) << '\n';
      }
  return csv.str();
}

std::string motion_distribution_svg(std::span<const MotionStatistics> datasets) {
  const int group_width = kMotionTypes * 40 + 40, width = 80 + group_width * static_cast<int>(datasets.size()),
            height = 360;
  const int plot_top = 40, plot_bottom = 300;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"10\" y=\"20\" font-size=\"14\">History motion types per dataset (share of pairs)</text>\n";
  for (int tick = 0; tick <= 100; tick += 25) {
    const int y = plot_bottom - (plot_bottom - plot_top) * tick / 100;
    svg << "<line x1=\"60\" x2=\"" << width - 10 << "\" y1=\"" << y << "\" y2=\"" << y << "\" stroke=\"#ddd\"/>"
        << "<text x=\"55\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << tick << "%</text>\n";
  }
  for (size_t d = 0; d < datasets.size(); ++d) {
    const int x0 = 80 + static_cast<int>(d) * group_width;
    for (MotionType m : kAllMotionTypes) {
      const double share = datasets[d].history_share(m);
      const int h = static_cast<int>((plot_bottom - plot_top) * share);
      const int x = x0 + static_cast<int>(m) * 40;
      svg << "<rect x=\"" << x << "\" y=\"" << plot_bottom - h << "\" width=\"34\" height=\"" << h << "\" fill=\""
          << kBarColors[static_cast<int>(m)] << "\"><title>" << datasets[d].dataset << ' ' << motion_type_name(m) << ' '
          << percent(share) << "</title></rect>\n<text x=\"" << x + 17 << "\" y=\"" << plot_bottom - h - 4
          << "\" text-anchor=\"middle\" font-size=\"10\">" << fixed(100 * share, 1) << "</text>\n";
    }
    svg << "<text x=\"" << x0 + kMotionTypes * 20 << "\" y=\"" << plot_bottom + 20 << "\" text-anchor=\"middle\">"
        << datasets[d].dataset << " (" << datasets[d].pairs << ")</text>\n";
  }
  for (MotionType m : kAllMotionTypes) {
    const int x = 80 + static_cast<int>(m) * 110;
    svg << "<rect x=\"" << x << "\" y=\"" << height - 30 << "\" width=\"12\" height=\"12\" fill=\""
        << kBarColors[static_cast<int>(m)] << "\"/><text x=\"" << x + 16 << "\" y=\"" << height - 20 << "\">"
        << motion_type_name(m) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

std::string motion_transition_heatmap_svg(const MotionStatistics& s) {
  const int cell = 80, left = 110, top = 60;
  const int width = left + kMotionTypes * cell + 20, height = top + kMotionTypes * cell + 40;
  int64_t peak = 1;
  for (const auto& row : s.transitions) peak = std::max(peak, *std::max_element(row.begin(), row.end()));
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"10\" y=\"20\" font-size=\"14\">" << s.dataset << ": history (rows) → future (columns), share of "
      << s.pairs << " pairs</text>\n";
  for (MotionType from : kAllMotionTypes) {
    const int y = top + static_cast<int>(from) * cell;
    svg << "<text x=\"" << left - 6 << "\" y=\"" << y + cell / 2 + 4 << "\" text-anchor=\"end\">"
        << motion_type_name(from) << "</text>\n";
    for (MotionType to : kAllMotionTypes) {
      const int x = left + static_cast<int>(to) * cell;
      const int64_t count = s.transitions[static_cast<size_t>(from)][static_cast<size_t>(to)];
      const double intensity = static_cast<double>(count) / static_cast<double>(peak);
      const int shade = 255 - static_cast<int>(200 * intensity);
      svg << "<rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << cell << "\" height=\"" << cell << "\" fill=\"rgb("
          << shade << ',' << shade << ",255)\" stroke=\"white\"/><text x=\"" << x + cell / 2 << "\" y=\""
          << y + cell / 2 + 4 << "\" text-anchor=\"middle\">"
          << fixed(s.pairs ? 100.0 * static_cast<double>(count) / static_cast<double>(s.pairs) : 0.0, 1)
          << "%</text>\n";
    }
  }
  for (MotionType to : kAllMotionTypes)
    svg << "<text x=\"" << left + static_cast<int>(to) * cell + cell / 2 << "\" y=\"" << top - 8
        << "\" text-anchor=\"middle\">" << motion_type_name(to) << "</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace up
