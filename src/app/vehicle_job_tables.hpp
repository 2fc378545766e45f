#pragma once
// The vehicle job's tables: per variant eigen.csv, least_damped.csv, sperling.csv, rms.csv, psd.csv and
// transmissibility.csv (README "Vehicle" outputs), comparison.csv across variants, and the time histories.
#include <optional>
#include <vector>

#include "pneushield/report/output.hpp"
#include "vehicle_job_config.hpp"
#include "vehicle_job_results.hpp"

namespace pneushield::vehicle_job {

struct VariantTables {
  Table eigen, least, sperling, rms, psd, trans;
};
VariantTables EmptyVariantTables();  // the columns
Table EmptyComparisonTable();

// Missing values are empty cells (a NaN would not compare equal to itself when runs are reproduced).
TableCell Cell(double value);

// One case's rows. critical_speed_m_s: its variant's critical speed (empty: stable over the scan).
void AddCaseRows(const CaseResult& c, const AnalysisSpec& analysis, const TrainChannels& channels,
                 const std::optional<double>& critical_speed_m_s, VariantTables* tables);
// One case's rows of comparison.csv: per car, lateral and vertical.
void AddComparisonRows(const CaseResult& c, const VariantSetup& variant, const TrainChannels& channels,
                       const std::optional<double>& critical_speed_m_s, Table* comparison);

// With nonlinear wheel-rail contacts, the car-body oscillation measures (CarOscillation): oscillation.csv
// per variant, and the same columns appended to comparison.csv's lateral rows (empty on vertical rows).
Table OscillationTable();
void AddOscillationRows(const CaseResult& c, const std::vector<std::string>& car_labels, Table* table);
// Appends the columns when some case has them; rows matched by variant, speed and car.
void AddOscillationColumns(const std::vector<CaseResult>& cases, const std::vector<VariantSetup>& variants,
                           const std::vector<std::string>& car_labels, Table* comparison);

// time_s and one column per history column.
Table HistoryTable(const TimeHistory& history);
// linearization.csv: per variant and speed with statistical linearisation, one row per element and
// quantity (subunit stroke sigma and amplitude, damper velocity sigma and c_eq, wheelset sigma and conicity).
Table LinearizationTable(const std::vector<CaseResult>& cases, const std::vector<VariantSetup>& variants);

}  // namespace pneushield::vehicle_job
