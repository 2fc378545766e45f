#pragma once
// Eigenvalue analysis of the finalized train model (README "Eigenvalues"): the first-order system in
// x = [q, q', port internal states], every mode with its frequency, damping ratio, dominant DOF and
// lateral share, the least-damped lateral mode and the critical speed. Dense Eigen throughout (a few
// hundred states at most).
#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "pneushield/vehicle/linear_model.hpp"

namespace pneushield::vehicle {

// x' = A x + B0 u + B1 u'. Ports' memoryless parts are folded into the stiffness and damping rows.
struct FirstOrderSystem {
  Eigen::MatrixXd A;       // N x N, N = 2n + port states
  Eigen::MatrixXd B0, B1;  // N x m
  int dof_count = 0;
  std::vector<int> port_state_offset;  // first state of each port (>= 2n)
  int StateCount() const { return static_cast<int>(A.rows()); }
};
FirstOrderSystem BuildFirstOrderSystem(const LinearTrainModel& model);
// The generalized stiffness and damping with the ports' memoryless parts (stiffness, damping) added.
Eigen::MatrixXd EffectiveStiffness(const LinearTrainModel& model);
Eigen::MatrixXd EffectiveDamping(const LinearTrainModel& model);

// The model split into uncoupled blocks (a symmetric train's lateral and vertical-longitudinal motions,
// cars without lateral joint elements, ...). Ports with the same linearisation and no track input act
// together as h(s) S, S = sum a a^T; each block realises its part of S with as many virtual ports as its
// rank, so the blocks are an exact (to round-off) equivalent of the whole model for the linear analyses.
struct StateBlock {
  std::vector<int> dofs;      // model DOF indices in this block
  LinearTrainModel model;     // the block's DOFs, all inputs, its (virtual) ports
  FirstOrderSystem system;
  bool all_lateral = false, none_lateral = false;
};
std::vector<StateBlock> DecoupledBlocks(const LinearTrainModel& model);

struct Mode {
  std::complex<double> eigenvalue;
  double frequency_Hz = 0.0;   // Im(s)/(2 pi) (>= 0: one of each conjugate pair)
  double damping_ratio = 0.0;  // -Re(s)/|s|
  int dominant_dof = -1;       // largest kinetic-energy share M_ii |v_i|^2 (port states excluded)
  std::string dominant_dof_name;
  double lateral_share = 0.0;  // kinetic-energy share of the y, phi, psi DOFs
  Eigen::VectorXcd shape;      // q part of the eigenvector (n)
};

enum class EigenStatus { kOk, kNotConverged };

struct ModalAnalysis {
  double speed_m_s = 0.0;
  EigenStatus status = EigenStatus::kOk;
  std::string message;
  std::vector<Mode> modes;  // by frequency, then damping ratio
  bool ok() const { return status == EigenStatus::kOk; }
};
// Modes of the whole model, block by block. Without shapes, blocks whose DOFs are all lateral (or none
// is) skip the eigenvectors: their modes then have lateral share 1 (or 0) and no dominant DOF.
ModalAnalysis ComputeModes(const LinearTrainModel& model, bool shapes = true);

struct LeastDampedOptions {
  double min_lateral_share = 0.5;
  double min_frequency_Hz = 0.1;  // below: skipped unless Re(s) > 0 (divergence, zeta = -1)
};
struct LeastDamped {
  bool found = false;
  Mode mode;
  double zeta = 0.0;  // the mode's damping ratio, or -1 for a divergence
};
LeastDamped LeastDampedLateralMode(const ModalAnalysis& analysis, const LeastDampedOptions& options = {});

struct CriticalSpeedOptions {
  double start_m_s = 20.0;
  double step_m_s = 5.0;
  double max_m_s = 600.0 / 3.6;
  double tolerance_m_s = 0.01;
  LeastDampedOptions least_damped;
};
struct CriticalSpeedResult {
  EigenStatus status = EigenStatus::kOk;
  std::string message;
  bool found = false;              // false: stable up to max_m_s
  bool unstable_at_start = false;  // zeta < 0 already at start_m_s (speed_m_s = start_m_s)
  double speed_m_s = 0.0;          // the bracket's midpoint, within tolerance_m_s of the crossing
  int evaluations = 0;
};
using ModelAtSpeed = std::function<LinearTrainModel(double speed_m_s)>;
// Scan from start in steps up to max (the last point at max), then bisection on the first sign change
// of the least-damped lateral mode's zeta.
CriticalSpeedResult FindCriticalSpeed(const ModelAtSpeed& build, const CriticalSpeedOptions& options = {});

// Modes at each speed (root-locus data).
std::vector<ModalAnalysis> RootLocus(const ModelAtSpeed& build, const std::vector<double>& speeds_m_s);

}  // namespace pneushield::vehicle
