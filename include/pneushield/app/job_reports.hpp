#pragma once
// The key numbers of report.html per job kind (report/html_report.hpp), registered beside each kind's
// run and validate functions in src/app/job_kinds.cpp. Each reads only what its kind wrote into the run
// folder, by the file names and columns of the kind's contract (DESIGN.md 4, VEHICLE.md 6), and throws
// InputError naming the file when a file or column it needs is missing.
#include <vector>

#include "pneushield/report/html_report.hpp"

namespace pneushield {

// K' and C_eq over 0.5-3 Hz (characteristics.csv, or comparison.csv across variants).
std::vector<ReportSection> CharacterizeReport(const ReportInputs& inputs);
// K' and C_eq of every condition (characteristics.csv) and the summary.
std::vector<ReportSection> SimulateReport(const ReportInputs& inputs);
std::vector<ReportSection> LoopsReport(const ReportInputs& inputs);
// The estimates with their standard errors and the fit's quality; the residual plots beside them.
std::vector<ReportSection> FitReport(const ReportInputs& inputs);
// The verdict (design.json statement) and the design: variables, constraints, what it achieves.
std::vector<ReportSection> DesignReport(const ReportInputs& inputs);
// The best points per objective (summary.json) and the Pareto front (pareto.csv).
std::vector<ReportSection> ExploreReport(const ReportInputs& inputs);
// The critical speeds; the motor car's (by type, from the config's car types) and every car's W and
// 5-s RMS at each speed per variant (sperling.csv, rms.csv of each variant's folder).
std::vector<ReportSection> VehicleReport(const ReportInputs& inputs);
// The equivalent conicity at 3 mm per variant (comparison.csv) and against amplitude per folder.
std::vector<ReportSection> ContactReport(const ReportInputs& inputs);
// The ride bands (ride_bands.csv: lateral and vertical W and the RMS per car and speed), the parameters
// that drive them (contributions.csv, the motor car's lateral W), the ranked extra rig tests
// (test_design.csv) and K' and C_eq bands over 0.5-3 Hz (characteristics_bands.csv).
std::vector<ReportSection> UncertaintyReport(const ReportInputs& inputs);

}  // namespace pneushield
