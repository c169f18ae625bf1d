#include "core/dictionary/dictionary_table.h"

#include <cstdio>
#include <vector>

namespace up {
namespace {

struct TableRow {
  std::string name;
  const MotionStatistics* statistics;
};

// Sources with pairs, in source-code order, then the dictionary.
std::vector<TableRow> table_rows(const TrajectoryDictionary& d) {
  std::vector<TableRow> rows;
  for (const MotionStatistics& s : d.input_motion)
    if (s.pairs > 0) rows.push_back({s.dataset, &s});
  rows.push_back({"dictionary", &d.entry_motion});
  return rows;
}

const std::array<int64_t, kMotionTypes>& counts_of(const MotionStatistics& s, bool history) {
  return history ? s.history : s.future;
}

double turn_share(const std::array<int64_t, kMotionTypes>& counts, int64_t total) {
  const int64_t turns =
      counts[static_cast<int>(MotionType::kLeftTurn)] + counts[static_cast<int>(MotionType::kRightTurn)];
  return total == 0 ? 0.0 : static_cast<double>(turns) / static_cast<double>(total);
}

std::string format(const char* pattern, auto... values) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, values...);
  return buffer;
}

std::string markdown_table(const TrajectoryDictionary& d, bool history) {
  std::string out = "| Dataset | Stationary | Forward | Left Turn | Right Turn | Total | Turns |\n";
  out += "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const TableRow& row : table_rows(d)) {
    const auto& c = counts_of(*row.statistics, history);
    out +=
        format("| %s | %lld | %lld | %lld | %lld | %lld | %.2f %% |\n", row.name.c_str(), static_cast<long long>(c[0]),
               static_cast<long long>(c[1]), static_cast<long long>(c[2]), static_cast<long long>(c[3]),
               static_cast<long long>(row.statistics->pairs), 100.0 * turn_share(c, row.statistics->pairs));
  }
  return out;
}

}  // namespace

std::string dictionary_table_markdown(const TrajectoryDictionary& d) {
  const MotionThresholds& t = d.config.motion;
  std::string out = "# Trajectory dictionary: motion types (paper Table 1)\n\n";
  out += format("%lld input pairs in %lld non-empty bins give %lld entries.\n\n", static_cast<long long>(d.input_pairs),
                static_cast<long long>(d.bins), static_cast<long long>(d.size()));
  out += "## By the motion type of the history\n\n" + markdown_table(d, true);
  out += "\n## By the motion type of the future\n\n" + markdown_table(d, false);
  out += format(
      "\nThresholds: stationary if mean speed < %.3g m/s; a turn if the net heading change exceeds %.3g rad, "
      "or the mean yaw rate exceeds %.3g rad/s with mean curvature above %.3g 1/m (core/data/motion_type.h).\n",
      t.stationary_speed, t.turn_heading, t.turn_yaw_rate, t.turn_curvature);
  return out;
}

std::string dictionary_table_csv(const TrajectoryDictionary& d) {
  std::string out = "dataset,part,stationary,forward,left_turn,right_turn,total,turn_share\n";
  for (bool history : {true, false})
    for (const TableRow& row : table_rows(d)) {
      const auto& c = counts_of(*row.statistics, history);
      out += format("%s,%s,%lld,%lld,%lld,%lld,%lld,%.6f\n", row.name.c_str(), history ? "history" : "future",
                    static_cast<long long>(c[0]), static_cast<long long>(c[1]), static_cast<long long>(c[2]),
                    static_cast<long long>(c[3]), static_cast<long long>(row.statistics->pairs),
                    turn_share(c, row.statistics->pairs));
    }
  return out;
}

}  // namespace up
