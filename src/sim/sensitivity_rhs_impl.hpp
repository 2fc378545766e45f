#pragma once
// The right-hand side of the variational columns, shared by both loop integrators (CVODES and the
// explicit Runge-Kutta one) so they integrate the same equations in the same arithmetic order:
//   initial-state columns  s_k' = J(t, y) s_k;
//   the frequency column   adds -f(x(t), 0, y)/omega (d/d omega of the stroke's x_dot term at
//                          fixed phase);
//   parameter columns      add scale_k * df/dp_k.
// `column(k)` gives s_k (const double*), `column_dot(k)` gives s_k' (double*).

namespace pneushield::sim_internal {

template <typename Column, typename ColumnDot>
void ApplyStateJacobian(int n, const double* jacobian, int columns, Column column, ColumnDot column_dot) {
  for (int k = 0; k < columns; ++k) {
    const double* s = column(k);
    double* s_dot = column_dot(k);
    for (int i = 0; i < n; ++i) {
      double sum = 0.0;
      for (int j = 0; j < n; ++j) sum += jacobian[i * n + j] * s[j];
      s_dot[i] = sum;
    }
  }
}

inline void AddFrequencySource(int n, const double* rest_derivatives, double omega, double* s_dot) {
  for (int i = 0; i < n; ++i) s_dot[i] -= rest_derivatives[i] / omega;
}

// parameter_jacobian is n x parameter_count row-major; column first + k takes parameter indices[k].
template <typename ColumnDot>
void AddParameterSources(int n, const double* parameter_jacobian, int parameter_count, const int* indices,
                         const double* scales, int count, int first, int columns, ColumnDot column_dot) {
  for (int k = 0; k < count && first + k < columns; ++k) {
    double* s_dot = column_dot(first + k);
    const int p = indices[k];
    for (int i = 0; i < n; ++i) s_dot[i] += scales[k] * parameter_jacobian[i * parameter_count + p];
  }
}

}  // namespace pneushield::sim_internal
