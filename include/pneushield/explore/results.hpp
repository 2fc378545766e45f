#pragma once
// What an exploration reports, computed from its results table alone, so a merged set of shards
// reports exactly what the unsharded run does: summary.json (best points, failures by cause),
// pareto.csv (the K'-C_eq trade-off per subunit count at the reference condition) and the plot
// specifications (heat maps over pairs of variables, the Pareto front).
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pneushield/explore/explore.hpp"
#include "pneushield/explore/shard.hpp"
#include "pneushield/report/output.hpp"
#include "pneushield/report/plot.hpp"

namespace pneushield {

// The Pareto front per subunit count: points that no other point of the same count beats in both
// K' and C_eq at the reference condition (both maximised). Columns: subunit_count, index, the
// variables, K' and C_eq at the reference condition; sorted by subunit count, then K' ascending.
// Points whose status is not "ok" never enter.
Table ParetoTable(const ExploreSpec& spec, int base_subunit_count, const Table& results);

// summary.json without the run's execution facts (the caller adds "execution": timing, threads,
// resumed points), so equal tables give equal summaries:
// {kind, name, points: {sweep_total, in_table, ok, failed}, shard, status, failures_by_cause,
//  reference_condition, best: {objective: [...], k_storage: [...], c_eq: [...]}, pareto: {per count},
//  metric_definitions, objective (when a target is set)}.
nlohmann::json SummarizeExplore(const ExploreSpec& spec, const std::string& name, const Table& results,
                                long sweep_total, const Shard& shard, int base_subunit_count);

// Heat maps of the objective (with a target) and of C_eq at the reference condition over every pair
// of variables. Where several points share a pair of values (grids), the best one shows (lowest
// objective, highest C_eq), which the colour-bar label says. File names are
// "plots/<metric>__<x>__<y>.svg".
std::vector<std::pair<std::string, HeatmapSpec>> ExploreHeatmaps(const ExploreSpec& spec, const Table& results);
// K' against C_eq at the reference condition: every ok point faint, the front per subunit count.
PlotSpec ParetoPlot(const ExploreSpec& spec, const Table& results, const Table& pareto);

}  // namespace pneushield
