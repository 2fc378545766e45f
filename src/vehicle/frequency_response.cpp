#include "pneushield/vehicle/frequency_response.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/describing_function.hpp"
#include "pneushield/vehicle/eigen_analysis.hpp"

namespace pneushield::vehicle {
namespace {

using Cd = std::complex<double>;
constexpr int kComponents = 3;
constexpr int kChunk = 256;  // frequencies per dense product
// Frequencies per chunk of the low-rank spectra: its modal amplitudes (N rows, [Re | Im]) stay in cache.
constexpr int kLowRankChunk = 128;

// Below this reciprocal condition of the eigenvector matrix the modal path is not trusted for a block.
constexpr double kMinEigenvectorRcond = 1e-12;

// A modal block in real coordinates, for the low-rank spectra: x = T z with T's columns Re v, Im v of each
// complex pair (the one with Im lambda > 0) and v of each real mode, so z' = L z + ... with L block diagonal
// ([s w; -w s] per pair). Input, output and force maps are then real, the products over the inputs and
// modes real matrix times complex vectors, half the work of the complex modal form.
struct RealModalForm {
  bool ok = false;
  // Per row of z: the mode (index into lambda) and, for a pair, the conjugate's index; -1 for a second row.
  std::vector<int> mode, conjugate;
  Eigen::MatrixXd c;                 // outputs_b x N
  Eigen::MatrixXd wf;                // N x s_count: T^-1 times the force input
  Eigen::MatrixXd force_outputs;     // outputs_b*s_count x N: row i + outputs_b*l, against the resolvent rows
  // Per component: inputs merged by delay (columns into the distinct delays `delays`), L-folded as wt/dt.
  std::vector<int> delays[kComponents];
  Eigen::MatrixXd bt[kComponents], dt[kComponents], d1[kComponents];
};

struct ModalBlock {
  bool modal = true;
  std::vector<int> outputs;  // rows of this block's output maps (indices into the selected outputs)
  Eigen::VectorXcd lambda;
  Eigen::MatrixXcd cv;       // outputs_b x N: output map times eigenvectors
  Eigen::MatrixXcd w0, w1;   // N x m: V^-1 B0, V^-1 B1
  Eigen::MatrixXd d0, d1;    // outputs_b x m: feed-through of u and u' (accelerations)
  // Fallback: the block's first-order matrices and output map.
  Eigen::MatrixXd a, b0, b1, cy;
  // Per component: the columns of its inputs.
  Eigen::MatrixXcd w0k[kComponents], w1k[kComponents];
  Eigen::MatrixXd d0k[kComponents], d1k[kComponents];
  // With jw/(jw - l) = 1 + l/(jw - l) the u' term folds into the u term: wt = w0 + diag(l) w1 and a
  // feed-through dt = d0 + cv w1, halving the product over the inputs.
  Eigen::MatrixXcd wt[kComponents], dt[kComponents];
  bool has_d1[kComponents] = {false, false, false};
  bool excited[kComponents] = {false, false, false};
  bool has_w1[kComponents] = {false, false, false};
  // Low-rank path: the block's share of the generalized deflections s (s_count of them from s_offset),
  // their rows among `outputs`, the force inputs' modal (or fallback) matrix and the outputs'
  // feed-through of them.
  int s_offset = 0, s_count = 0;
  std::vector<int> s_rows;
  Eigen::MatrixXcd wf;
  Eigen::MatrixXd bf, df;
  RealModalForm real;
};

// The generalized deflections of the describing-function ports within one block: an orthonormal basis
// (in the block's DOF order) of the span of their rows.
struct DeflectionBasis {
  std::vector<int> dofs;
  int offset = 0;
  Eigen::MatrixXd u;  // nb x r_b
};

// Below this share of a block's largest singular value a direction of the ports' deflections is round-off.
constexpr double kRankTolerance = 1e-12;


// The modal resolvent 1/(jw - lambda) at the angular frequencies w, into re and im, in real arithmetic:
// std::complex division is slow and its overflow guards are not needed here.
void ModeResolvent(Cd lambda, const Eigen::RowVectorXd& w, double* __restrict re_out, double* __restrict im_out) {
  const double re = -lambda.real(), li = lambda.imag();
  const double* __restrict wc = w.data();
  for (int c = 0; c < static_cast<int>(w.size()); ++c) {
    const double imag = wc[c] - li;
    const double inv = 1.0 / (re * re + imag * imag);
    re_out[c] = re * inv;
    im_out[c] = -imag * inv;
  }
}

// The modal resolvents of a block at the angular frequencies w (N x w.size()).
void ModalResolvent(const ModalBlock& b, const Eigen::RowVectorXd& w, Eigen::MatrixXcd* r) {
  const int nc = static_cast<int>(w.size());
  r->resize(b.lambda.size(), nc);
  std::vector<double> re(nc), im(nc);
  for (int p = 0; p < b.lambda.size(); ++p) {
    ModeResolvent(b.lambda(p), w, re.data(), im.data());
    for (int c = 0; c < nc; ++c) (*r)(p, c) = Cd(re[c], im[c]);
  }
}

// Chunk quantities over frequencies, [Re | Im] in one row: rows contiguous, so the per-frequency
// complex products below vectorize over the frequencies.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The resolvent (jw - L)^-1 of a block's real form at the angular frequencies w, as rows: a real mode's row
// its modal resolvent r; a pair's first row its diagonal entry (r + r')/2 and second row its upper
// off-diagonal entry -j (r - r')/2 (the lower one is minus that), r' the conjugate mode's resolvent.
void ResolventRows(const ModalBlock& b, const Eigen::RowVectorXd& w, RowMatrix* out, std::vector<double>* scratch) {
  const RealModalForm& rf = b.real;
  const int n = static_cast<int>(b.lambda.size()), nc = static_cast<int>(w.size());
  out->resize(n, 2 * nc);
  scratch->resize(4 * static_cast<std::size_t>(nc));
  double *ar = scratch->data(), *ai = ar + nc, *br = ai + nc, *bi = br + nc;
  for (int p = 0; p < n; ++p) {
    double *pr = out->row(p).data(), *pi = pr + nc;
    if (rf.conjugate[p] < 0) {
      ModeResolvent(b.lambda(rf.mode[p]), w, pr, pi);
      continue;
    }
    ModeResolvent(b.lambda(rf.mode[p]), w, ar, ai);
    ModeResolvent(b.lambda(rf.conjugate[p]), w, br, bi);
    double *qr = out->row(p + 1).data(), *qi = qr + nc;
    for (int c = 0; c < nc; ++c) {
      pr[c] = 0.5 * (ar[c] + br[c]);
      pi[c] = 0.5 * (ai[c] + bi[c]);
      qr[c] = 0.5 * (ai[c] - bi[c]);
      qi[c] = -0.5 * (ar[c] - br[c]);
    }
    ++p;
  }
}

// One pair's rows of ApplyResolvent: x_p = d g_p + o g_q, x_q = d g_q - o g_p per lane (d, o the diagonal
// and upper off-diagonal resolvent entries).
void PairResolvent(int nc, const double* __restrict d_re, const double* __restrict d_im,
                   const double* __restrict o_re, const double* __restrict o_im, const double* __restrict p_re,
                   const double* __restrict p_im, const double* __restrict q_re, const double* __restrict q_im,
                   double* __restrict xp_re, double* __restrict xp_im, double* __restrict xq_re,
                   double* __restrict xq_im) {
  for (int c = 0; c < nc; ++c) {
    const double dr = d_re[c], di = d_im[c], orr = o_re[c], oi = o_im[c];
    const double pr = p_re[c], pi = p_im[c], qr = q_re[c], qi = q_im[c];
    xp_re[c] = dr * pr - di * pi + (orr * qr - oi * qi);
    xp_im[c] = dr * pi + di * pr + (orr * qi + oi * qr);
    xq_re[c] = dr * qr - di * qi - (orr * pr - oi * pi);
    xq_im[c] = dr * qi + di * qr - (orr * pi + oi * pr);
  }
}

// x = (jw - L)^-1 g per frequency, g and x N x [Re | Im], res from ResolventRows. One pass over the
// lanes per mode (a pair's four output rows from its eight input rows at once: the chunk rows do not
// stay in L1).
void ApplyResolvent(const RealModalForm& rf, const RowMatrix& res, const RowMatrix& g, RowMatrix* x) {
  const int n = static_cast<int>(g.rows()), nc = static_cast<int>(g.cols() / 2);
  x->resize(n, 2 * nc);
  for (int p = 0; p < n; ++p) {
    const double *rdr = res.row(p).data(), *rdi = rdr + nc, *gpr = g.row(p).data(), *gpi = gpr + nc;
    double *xpr = x->row(p).data(), *xpi = xpr + nc;
    if (rf.conjugate[p] < 0) {
      for (int c = 0; c < nc; ++c) {
        xpr[c] = rdr[c] * gpr[c] - rdi[c] * gpi[c];
        xpi[c] = rdr[c] * gpi[c] + rdi[c] * gpr[c];
      }
      continue;
    }
    const double *ror = res.row(p + 1).data(), *roi = ror + nc, *gqr = g.row(p + 1).data(), *gqi = gqr + nc;
    double *xqr = x->row(p + 1).data(), *xqi = xqr + nc;
    // x is neither res nor g (restrict: too many pointers for the compiler's run-time alias checks).
    PairResolvent(nc, rdr, rdi, ror, roi, gpr, gpi, gqr, gqi, xpr, xpi, xqr, xqi);
    ++p;
  }
}

// Rows [i, i + kRows) of y (+)= a x, four lanes at a time in registers (Array2d: one SSE2 register), over
// the terms nonzero in any of these rows (the port products and input maps have many zeros; the others
// add exact zeros). `from_y`: each sum starts at y and adds the terms in order; otherwise it starts at
// zero and, with `accumulate`, is added to y at the end. The column remainder takes every term.
template <int kRows>
void RowBlockProduct(const Eigen::MatrixXd& a, int i, const RowMatrix& x, RowMatrix* y, bool accumulate, bool from_y,
                     std::vector<double>* slab, std::vector<const double*>* term_rows) {
  using Lanes = Eigen::Array2d;
  using ConstLanes = Eigen::Map<const Lanes>;
  const int terms = static_cast<int>(a.cols()), cols = static_cast<int>(x.cols());
  // a's rows, each entry twice, so the inner loop multiplies lanes by lanes; the x row of each term.
  slab->resize(static_cast<std::size_t>(terms) * kRows * 2);
  term_rows->resize(terms);
  int nonzero = 0;
  for (int p = 0; p < terms; ++p) {
    if (a.block(i, p, kRows, 1).isZero(0.0)) continue;
    (*term_rows)[nonzero] = x.data() + static_cast<std::ptrdiff_t>(p) * cols;
    for (int r = 0; r < kRows; ++r) (*slab)[(nonzero * kRows + r) * 2] = (*slab)[(nonzero * kRows + r) * 2 + 1] = a(i + r, p);
    ++nonzero;
  }
  const double* const slab_data = slab->data();
  const double* const* const rows_of = term_rows->data();
  int c = 0;
  for (; c + 4 <= cols; c += 4) {
    Lanes s[kRows][2];
    for (int r = 0; r < kRows; ++r) {
      if (from_y) {
        const double* yr = y->data() + static_cast<std::ptrdiff_t>(i + r) * cols + c;
        s[r][0] = ConstLanes(yr);
        s[r][1] = ConstLanes(yr + 2);
      } else {
        s[r][0] = s[r][1] = Lanes::Zero();
      }
    }
    for (int n = 0; n < nonzero; ++n) {
      const double* xp = rows_of[n] + c;
      const double* ap = slab_data + n * kRows * 2;
      const Lanes x0 = ConstLanes(xp), x1 = ConstLanes(xp + 2);
      for (int r = 0; r < kRows; ++r) {
        const Lanes ar = ConstLanes(ap + 2 * r);
        s[r][0] += ar * x0;
        s[r][1] += ar * x1;
      }
    }
    for (int r = 0; r < kRows; ++r) {
      double* yr = y->data() + static_cast<std::ptrdiff_t>(i + r) * cols + c;
      Eigen::Map<Lanes> y0(yr), y1(yr + 2);
      if (accumulate && !from_y) {
        y0 += s[r][0];
        y1 += s[r][1];
      } else {
        y0 = s[r][0];
        y1 = s[r][1];
      }
    }
  }
  for (; c < cols; ++c)
    for (int r = 0; r < kRows; ++r) {
      if (from_y) {
        double sum = accumulate ? (*y)(i + r, c) : 0.0;
        for (int p = 0; p < terms; ++p)
          if (a(i + r, p) != 0.0) sum += a(i + r, p) * x(p, c);
        (*y)(i + r, c) = sum;
      } else {
        double sum = 0.0;
        for (int p = 0; p < terms; ++p) sum += a(i + r, p) * x(p, c);
        (*y)(i + r, c) = accumulate ? (*y)(i + r, c) + sum : sum;
      }
    }
}

// y (+)= a x for a small constant a (col-major) and chunk rows x: four rows of y at a time, then the last
// one to three rows together (accumulating, their sums start at y: the order of a row-by-row product), no
// packing (the products here have 1-50 rows and 1-50 terms, where a general product's packing dominates).
void ChunkProduct(const Eigen::MatrixXd& a, const RowMatrix& x, RowMatrix* y, bool accumulate) {
  const int rows = static_cast<int>(a.rows());
  if (!accumulate) y->resize(rows, x.cols());
  std::vector<double> slab;
  std::vector<const double*> term_rows;
  int i = 0;
  for (; i + 4 <= rows; i += 4) RowBlockProduct<4>(a, i, x, y, accumulate, false, &slab, &term_rows);
  switch (rows - i) {
    case 3: RowBlockProduct<3>(a, i, x, y, accumulate, accumulate, &slab, &term_rows); break;
    case 2: RowBlockProduct<2>(a, i, x, y, accumulate, accumulate, &slab, &term_rows); break;
    case 1: RowBlockProduct<1>(a, i, x, y, accumulate, accumulate, &slab, &term_rows); break;
    default: break;
  }
}

// Complex rows of n lanes stored [Re | Im]: dst += a b per lane.
void MulAdd(int n, const double* a, const double* b, double* dst) {
  const double *ar = a, *ai = a + n, *br = b, *bi = b + n;
  double *dr = dst, *di = dst + n;
  for (int c = 0; c < n; ++c) {
    const double re = ar[c] * br[c] - ai[c] * bi[c], im = ar[c] * bi[c] + ai[c] * br[c];
    dr[c] += re;
    di[c] += im;
  }
}

// Solves M x = b in place for n independent systems (the lanes) of size r: m holds r*r complex rows (row
// i * r + j) of n lanes, each rhs r rows. Gaussian elimination with partial pivoting chosen per lane (rows
// swapped per lane), the arithmetic over the lanes at once; m is overwritten, inverse holds 1/pivot.
void SolveInPlace(int r, int n, double* m, const std::vector<double*>& rhs, RowMatrix* inverse) {
  const int stride = 2 * n;
  auto at = [&](int i, int j) { return m + static_cast<std::ptrdiff_t>(i * r + j) * stride; };
  inverse->resize(r, stride);
  std::vector<double> l(stride);
  for (int j = 0; j < r; ++j) {
    for (int c = 0; c < n; ++c) {
      int best = j;
      double best_norm = at(j, j)[c] * at(j, j)[c] + at(j, j)[n + c] * at(j, j)[n + c];
      for (int i = j + 1; i < r; ++i) {
        const double v = at(i, j)[c] * at(i, j)[c] + at(i, j)[n + c] * at(i, j)[n + c];
        if (v > best_norm) best = i, best_norm = v;
      }
      if (best == j) continue;
      for (int q = j; q < r; ++q) {
        std::swap(at(j, q)[c], at(best, q)[c]);
        std::swap(at(j, q)[n + c], at(best, q)[n + c]);
      }
      for (double* b : rhs) {
        std::swap(b[j * stride + c], b[best * stride + c]);
        std::swap(b[j * stride + n + c], b[best * stride + n + c]);
      }
    }
    double *ir = inverse->row(j).data(), *ii = ir + n;
    const double *pr = at(j, j), *pi = pr + n;
    for (int c = 0; c < n; ++c) {
      const double s = 1.0 / (pr[c] * pr[c] + pi[c] * pi[c]);
      ir[c] = pr[c] * s;
      ii[c] = -pi[c] * s;
    }
    for (int i = j + 1; i < r; ++i) {
      // l = -M_ij / M_jj, then row i += l row j.
      const double *ar = at(i, j), *ai = ar + n;
      for (int c = 0; c < n; ++c) {
        l[c] = -(ar[c] * ir[c] - ai[c] * ii[c]);
        l[n + c] = -(ar[c] * ii[c] + ai[c] * ir[c]);
      }
      for (int q = j + 1; q < r; ++q) MulAdd(n, l.data(), at(j, q), at(i, q));
      for (double* b : rhs) MulAdd(n, l.data(), b + j * stride, b + i * stride);
    }
  }
  for (int j = r - 1; j >= 0; --j)
    for (double* b : rhs) {
      double* bj = b + j * stride;
      for (int q = j + 1; q < r; ++q) {
        // bj -= M_jq b_q.
        const double *ar = at(j, q), *ai = ar + n, *xr = b + q * stride, *xi = xr + n;
        for (int c = 0; c < n; ++c) {
          bj[c] -= ar[c] * xr[c] - ai[c] * xi[c];
          bj[n + c] -= ar[c] * xi[c] + ai[c] * xr[c];
        }
      }
      const double *ir = inverse->row(j).data(), *ii = ir + n;
      for (int c = 0; c < n; ++c) {
        const double re = bj[c] * ir[c] - bj[n + c] * ii[c], im = bj[c] * ii[c] + bj[n + c] * ir[c];
        bj[c] = re;
        bj[n + c] = im;
      }
    }
}

}  // namespace

struct FrequencyResponse::Impl {
  LinearTrainModel model;
  std::vector<int> outputs;
  ResponseMethod method = ResponseMethod::kModal;
  Eigen::MatrixXd acc, disp, im, iam;  // outputs x n (acc, disp), outputs x m (im, iam)
  std::vector<int> inputs_of[kComponents];
  Eigen::VectorXd delay;                // m
  Eigen::MatrixXd imk[kComponents], iamk[kComponents];
  std::vector<ModalBlock> blocks;
  // Low-rank path: outputs [0, ny_user) are the caller's, then `rank` generalized deflections s; the
  // ports' deflections d_p = coef.col(p) . s, their forces -D(f) s with D = sum_p k_p(f) coef_p coef_p^T.
  bool low_rank = false;
  int ny_user = 0, rank = 0;
  std::vector<std::function<Cd(double)>> port_stiffness;
  // When every port is a describing-function blend on one frequency grid: the blends, and one of the
  // functions on that grid (each chunk frequency is located once for all ports).
  std::vector<const DescribingFunctionBlend*> port_blends;
  const DescribingFunction* shared_grid = nullptr;
  std::vector<Eigen::MatrixXd> port_outer;  // coef_p coef_p^T
  // D is symmetric: rows SymmetricRow(i, j) = coef_ip coef_jp for i <= j, one column per port.
  Eigen::MatrixXd port_products;
  int SymmetricRow(int i, int j) const {
    if (i > j) std::swap(i, j);
    return i * rank - i * (i - 1) / 2 + (j - i);
  }
  std::vector<DeflectionBasis> bases;
  std::vector<double> distinct_delay;  // the inputs' delays, each once; delay_index: per input
  std::vector<int> delay_index;

  // The model without the describing-function ports, with the generalized deflections s as outputs
  // after the caller's: per decoupled block, an orthonormal basis of the ports' deflection rows.
  void InitLowRank(const LinearTrainModel& full, const std::vector<int>& selected) {
    model = full;
    model.ports.clear();
    std::vector<const Port*> ports;
    for (const Port& p : full.ports) {
      if (p.dynamic_stiffness) ports.push_back(&p);
      else model.ports.push_back(p);
    }
    outputs = selected;
    ny_user = static_cast<int>(selected.size());
    const int n = model.DofCount(), np = static_cast<int>(ports.size());
    std::vector<Eigen::MatrixXd> coef_of;
    for (const StateBlock& sb : DecoupledBlocks(model)) {
      const int nb = static_cast<int>(sb.dofs.size());
      Eigen::MatrixXd ab(nb, np);
      for (int p = 0; p < np; ++p)
        for (int i = 0; i < nb; ++i) ab(i, p) = ports[p]->a(sb.dofs[i]);
      if (ab.isZero(0.0)) continue;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(ab, Eigen::ComputeThinU);
      const Eigen::VectorXd& sv = svd.singularValues();
      int rb = 0;
      while (rb < sv.size() && sv(rb) > kRankTolerance * sv(0)) ++rb;
      DeflectionBasis basis{sb.dofs, rank, svd.matrixU().leftCols(rb)};
      coef_of.push_back(basis.u.transpose() * ab);
      for (int j = 0; j < rb; ++j) {
        OutputChannel ch;
        ch.name = "deflection." + std::to_string(rank + j);
        ch.unit = "m";
        ch.displacement_map = Eigen::RowVectorXd::Zero(n);
        for (int i = 0; i < nb; ++i) ch.displacement_map(sb.dofs[i]) = basis.u(i, j);
        outputs.push_back(static_cast<int>(model.outputs.size()));
        model.outputs.push_back(std::move(ch));
      }
      rank += rb;
      bases.push_back(std::move(basis));
    }
    Eigen::MatrixXd coef(rank, np);
    for (std::size_t b = 0; b < bases.size(); ++b) coef.middleRows(bases[b].offset, coef_of[b].rows()) = coef_of[b];
    for (int p = 0; p < np; ++p) {
      port_stiffness.push_back(ports[p]->dynamic_stiffness);
      port_outer.push_back(coef.col(p) * coef.col(p).transpose());
    }
    for (const Port* p : ports) {
      const DescribingFunctionBlend* blend = p->describing_function.get();
      if (!blend || !blend->one_grid || !SameGrid(*blend->lo, *ports.front()->describing_function->lo)) {
        port_blends.clear();
        break;
      }
      port_blends.push_back(blend);
    }
    if (!port_blends.empty()) shared_grid = port_blends.front()->lo.get();
    port_products.resize(rank * (rank + 1) / 2, np);
    for (int p = 0; p < np; ++p)
      for (int i = 0; i < rank; ++i)
        for (int j = i; j < rank; ++j) port_products(SymmetricRow(i, j), p) = coef(i, p) * coef(j, p);
  }

  Eigen::MatrixXcd PortMatrix(double f) const {
    // Re and Im apart: real outer products, no complex temporaries per port.
    Eigen::MatrixXd re = Eigen::MatrixXd::Zero(rank, rank), im_part = Eigen::MatrixXd::Zero(rank, rank);
    for (std::size_t p = 0; p < port_stiffness.size(); ++p) {
      const Cd k = port_stiffness[p](f);
      re.noalias() += k.real() * port_outer[p];
      im_part.noalias() += k.imag() * port_outer[p];
    }
    Eigen::MatrixXcd d(rank, rank);
    d.real() = re;
    d.imag() = im_part;
    return d;
  }

  Eigen::MatrixXd Columns(const Eigen::MatrixXd& x, int k) const {
    Eigen::MatrixXd out(x.rows(), inputs_of[k].size());
    for (std::size_t j = 0; j < inputs_of[k].size(); ++j) out.col(j) = x.col(inputs_of[k][j]);
    return out;
  }
  Eigen::MatrixXcd Columns(const Eigen::MatrixXcd& x, int k) const {
    Eigen::MatrixXcd out(x.rows(), inputs_of[k].size());
    for (std::size_t j = 0; j < inputs_of[k].size(); ++j) out.col(j) = x.col(inputs_of[k][j]);
    return out;
  }

  // The block in real modal coordinates (RealModalForm); ok = false leaves the block to the per-frequency
  // low-rank transfer.
  void BuildRealForm(const Eigen::MatrixXcd& v, const Eigen::MatrixXd& cy, const FirstOrderSystem& sys,
                     ModalBlock* mb) const {
    RealModalForm& rf = mb->real;
    const Eigen::VectorXcd& lambda = mb->lambda;
    const int N = static_cast<int>(lambda.size());
    Eigen::MatrixXd t(N, N);
    std::vector<bool> used(N, false);
    for (int i = 0; i < N; ++i) {
      if (used[i]) continue;
      used[i] = true;
      const int row = static_cast<int>(rf.mode.size());
      if (lambda(i).imag() == 0.0) {
        rf.mode.push_back(i);
        rf.conjugate.push_back(-1);
        t.col(row) = v.col(i).real();
        continue;
      }
      // The conjugate of a real matrix's eigenvalue is in the spectrum exactly (EigenSolver forms the pair).
      int j = -1;
      for (int c = 0; c < N && j < 0; ++c)
        if (!used[c] && lambda(c) == std::conj(lambda(i))) j = c;
      if (j < 0) return;
      used[j] = true;
      const int rep = lambda(i).imag() > 0.0 ? i : j, other = rep == i ? j : i;
      rf.mode.insert(rf.mode.end(), {rep, -1});
      rf.conjugate.insert(rf.conjugate.end(), {other, -1});
      t.col(row) = v.col(rep).real();
      t.col(row + 1) = v.col(rep).imag();
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(t);
    if (!(lu.rcond() > kMinEigenvectorRcond)) return;
    // L z for z = T^-1 x: per pair [s w; -w s], per real mode lambda.
    auto apply_l = [&](const Eigen::MatrixXd& z) {
      Eigen::MatrixXd out(z.rows(), z.cols());
      for (int p = 0; p < N; ++p) {
        const Cd l = lambda(rf.mode[p] >= 0 ? rf.mode[p] : rf.mode[p - 1]);
        if (rf.conjugate[p] >= 0) out.row(p) = l.real() * z.row(p) + l.imag() * z.row(p + 1);
        else if (rf.mode[p] < 0) out.row(p) = -l.imag() * z.row(p - 1) + l.real() * z.row(p);
        else out.row(p) = l.real() * z.row(p);
      }
      return out;
    };
    rf.c = cy * t;
    const Eigen::MatrixXd z0 = lu.solve(sys.B0), z1 = lu.solve(sys.B1);
    const Eigen::MatrixXd bt = z0 + apply_l(z1), dt = mb->d0 + rf.c * z1;
    const int ny_b = static_cast<int>(mb->outputs.size());
    for (int k = 0; k < kComponents; ++k) {
      // Inputs of one component at one delay share the factor exp(-jw tau): one column.
      std::vector<int>& cols = rf.delays[k];
      std::vector<Eigen::VectorXd> b_cols, d_cols, d1_cols;
      for (int input : inputs_of[k]) {
        if (bt.col(input).isZero(0.0) && dt.col(input).isZero(0.0) && mb->d1.col(input).isZero(0.0)) continue;
        const int u = delay_index[input];
        auto at = std::find(cols.begin(), cols.end(), u);
        if (at == cols.end()) {
          cols.push_back(u);
          b_cols.push_back(bt.col(input));
          d_cols.push_back(dt.col(input));
          d1_cols.push_back(mb->d1.col(input));
        } else {
          const std::size_t c = static_cast<std::size_t>(at - cols.begin());
          b_cols[c] += bt.col(input);
          d_cols[c] += dt.col(input);
          d1_cols[c] += mb->d1.col(input);
        }
      }
      const int mk = static_cast<int>(cols.size());
      rf.bt[k].resize(N, mk);
      rf.dt[k].resize(ny_b, mk);
      rf.d1[k].resize(ny_b, mk);
      for (int c = 0; c < mk; ++c) {
        rf.bt[k].col(c) = b_cols[c];
        rf.dt[k].col(c) = d_cols[c];
        rf.d1[k].col(c) = d1_cols[c];
      }
      if (rf.d1[k].isZero(0.0)) rf.d1[k].resize(ny_b, 0);
    }
    if (mb->s_count > 0) {
      // Forces to outputs, c R(w) wf, against the resolvent rows (see ResolventRows): per pair rows p, p+1
      // the terms of the diagonal and off-diagonal resolvent entries.
      rf.wf = lu.solve(mb->bf);
      const int r = mb->s_count;
      rf.force_outputs.resize(ny_b * r, N);
      for (int l = 0; l < r; ++l)
        for (int i = 0; i < ny_b; ++i) {
          auto row = rf.force_outputs.row(i + ny_b * l);
          for (int p = 0; p < N; ++p) {
            if (rf.conjugate[p] >= 0) {
              row(p) = rf.c(i, p) * rf.wf(p, l) + rf.c(i, p + 1) * rf.wf(p + 1, l);
              row(p + 1) = rf.c(i, p) * rf.wf(p + 1, l) - rf.c(i, p + 1) * rf.wf(p, l);
              ++p;
            } else {
              row(p) = rf.c(i, p) * rf.wf(p, l);
            }
          }
        }
    }
    rf.ok = true;
  }

  void BuildModal() {
    if (low_rank) {
      for (int i = 0; i < delay.size(); ++i) {
        const auto at = std::find(distinct_delay.begin(), distinct_delay.end(), delay(i));
        delay_index.push_back(static_cast<int>(at - distinct_delay.begin()));
        if (at == distinct_delay.end()) distinct_delay.push_back(delay(i));
      }
    }
    for (const StateBlock& sb : DecoupledBlocks(model)) {
      ModalBlock mb;
      const int nb = static_cast<int>(sb.dofs.size());
      const int N = sb.system.StateCount();
      // Output map restricted to the block: y = acc q'' + disp q, q'' = v' = rows [nb, 2nb) of the system.
      Eigen::MatrixXd acc_b(outputs.size(), nb), disp_b(outputs.size(), nb);
      for (int i = 0; i < nb; ++i) {
        acc_b.col(i) = acc.col(sb.dofs[i]);
        disp_b.col(i) = disp.col(sb.dofs[i]);
      }
      for (int o = 0; o < static_cast<int>(outputs.size()); ++o)
        if (!acc_b.row(o).isZero(0.0) || !disp_b.row(o).isZero(0.0)) mb.outputs.push_back(o);
      if (mb.outputs.empty() || N == 0) continue;
      Eigen::MatrixXd ab(mb.outputs.size(), nb), db(mb.outputs.size(), nb);
      for (std::size_t r = 0; r < mb.outputs.size(); ++r) {
        ab.row(r) = acc_b.row(mb.outputs[r]);
        db.row(r) = disp_b.row(mb.outputs[r]);
      }
      const auto& sys = sb.system;
      Eigen::MatrixXd cy = ab * sys.A.middleRows(nb, nb);
      cy.leftCols(nb) += db;
      mb.d0 = ab * sys.B0.middleRows(nb, nb);
      mb.d1 = ab * sys.B1.middleRows(nb, nb);
      Eigen::EigenSolver<Eigen::MatrixXd> es(sys.A, true);
      Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
      if (es.info() == Eigen::Success) lu.compute(es.eigenvectors());
      mb.modal = es.info() == Eigen::Success && lu.rcond() > kMinEigenvectorRcond;
      if (mb.modal) {
        mb.lambda = es.eigenvalues();
        mb.cv = cy * es.eigenvectors();
        mb.w0 = lu.solve(sys.B0.cast<Cd>());
        mb.w1 = lu.solve(sys.B1.cast<Cd>());
      } else {
        mb.a = sys.A;
        mb.b0 = sys.B0;
        mb.b1 = sys.B1;
        mb.cy = cy;
        mb.w0 = sys.B0.cast<Cd>();
        mb.w1 = sys.B1.cast<Cd>();
      }
      // Per component maps of the modal spectra (the low-rank spectra use the real form instead).
      for (int k = 0; k < kComponents && !low_rank; ++k) {
        mb.w0k[k] = Columns(mb.w0, k);
        mb.w1k[k] = Columns(mb.w1, k);
        mb.d0k[k] = Columns(mb.d0, k);
        mb.d1k[k] = Columns(mb.d1, k);
        mb.has_w1[k] = !mb.w1k[k].isZero(0.0) || !mb.d1k[k].isZero(0.0);
        mb.excited[k] = mb.has_w1[k] || !mb.w0k[k].isZero(0.0) || !mb.d0k[k].isZero(0.0);
        if (mb.modal) {
          mb.wt[k] = mb.w0k[k] + mb.lambda.asDiagonal() * mb.w1k[k];
          mb.dt[k] = mb.d0k[k].cast<Cd>() + mb.cv * mb.w1k[k];
        }
        mb.has_d1[k] = !mb.d1k[k].isZero(0.0);
      }
      if (low_rank) {
        for (const DeflectionBasis& basis : bases) {
          if (basis.dofs != sb.dofs) continue;
          const int rb = static_cast<int>(basis.u.cols());
          mb.s_offset = basis.offset;
          mb.s_count = rb;
          for (int j = 0; j < rb; ++j) {
            const auto it = std::find(mb.outputs.begin(), mb.outputs.end(), ny_user + basis.offset + j);
            PNEUSHIELD_CHECK(it != mb.outputs.end()) << "deflection " << j << " outside its block";
            mb.s_rows.push_back(static_cast<int>(it - mb.outputs.begin()));
          }
          // Forces f on s enter as M q'' = ... + U f: v' += M^-1 U f.
          const Eigen::MatrixXd minv_u = sb.model.M.ldlt().solve(basis.u);
          mb.bf = Eigen::MatrixXd::Zero(N, rb);
          mb.bf.middleRows(nb, nb) = minv_u;
          mb.df = ab * minv_u;
          if (mb.modal) mb.wf = lu.solve(mb.bf.cast<Cd>());
        }
        if (mb.modal) BuildRealForm(es.eigenvectors(), cy, sys, &mb);
      }
      blocks.push_back(std::move(mb));
    }
  }

  // Block response x = (jw - A)^-1 (B0 + jw B1) u through the modal or fallback path, output rows.
  Eigen::MatrixXcd BlockTransfer(const ModalBlock& b, double w) const {
    const Cd jw(0.0, w);
    if (b.modal) {
      Eigen::MatrixXcd beta = b.w0 + jw * b.w1;
      for (int r = 0; r < beta.rows(); ++r) beta.row(r) /= (jw - b.lambda(r));
      return b.cv * beta + (b.d0 + jw * b.d1).cast<Cd>();
    }
    Eigen::MatrixXcd z = -b.a.cast<Cd>();
    z.diagonal().array() += jw;
    const Eigen::MatrixXcd x = z.partialPivLu().solve((b.b0 + jw * b.b1).cast<Cd>().eval());
    return b.cy.cast<Cd>() * x + (b.d0 + jw * b.d1).cast<Cd>();
  }

  // The direct path's matrices, kept from one frequency to the next (a dense solve per frequency would
  // otherwise allocate and free them each time).
  struct DirectWorkspace {
    Eigen::MatrixXcd z, rhs, q;
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
    std::vector<int> support;
  };

  Eigen::MatrixXcd DirectTransfer(double w, DirectWorkspace* ws) const {
    const int n = model.DofCount();
    // Z = K - w^2 M + jw C and the right-hand side F0 + jw F1, Re and Im apart (real arithmetic, no complex
    // temporaries).
    Eigen::MatrixXcd& z = ws->z;
    Eigen::MatrixXcd& rhs = ws->rhs;
    z.resize(n, n);
    rhs.resize(n, model.InputCount());
    z.real() = (-w * w) * model.M + model.K;
    z.imag() = w * model.C;
    rhs.real() = model.F0;
    rhs.imag() = w * model.F1;
    std::vector<int>& support = ws->support;
    for (const Port& p : model.ports) {
      const Cd k = p.dynamic_stiffness ? p.dynamic_stiffness(w / (2.0 * M_PI)) : p.linear.DynamicStiffness(w);
      // k a a^T over the few DOFs a port's deflection involves.
      support.clear();
      for (int i = 0; i < n; ++i)
        if (p.a(i) != 0.0) support.push_back(i);
      for (int j : support)
        for (int i : support) {
          const double aa = p.a(i) * p.a(j);
          z(i, j) += Cd(k.real() * aa, k.imag() * aa);
        }
      if (!p.g.isZero(0.0)) rhs.noalias() -= k * (p.a * p.g.transpose()).cast<Cd>();
    }
    ws->lu.compute(z);
    ws->q = ws->lu.solve(rhs);
    return (disp.cast<Cd>() - (w * w) * acc.cast<Cd>()) * ws->q + (im - (w * w) * iam).cast<Cd>();
  }

  // Transfer summed per track component with its delays, outputs x components.
  Eigen::MatrixXcd ComponentSum(const Eigen::MatrixXcd& h, double f) const {
    const double w = 2.0 * M_PI * f;
    Eigen::MatrixXcd out = Eigen::MatrixXcd::Zero(h.rows(), kComponents);
    for (int i = 0; i < h.cols(); ++i)
      out.col(static_cast<int>(model.inputs[i].component)) += h.col(i) * std::exp(Cd(0.0, -w * delay(i)));
    return out;
  }

  // Open-loop transfer of the model without the ports to the outputs and s (h), and of the forces on s
  // (tf); then s = (I + T_ss D)^-1 s_open and y = y_open - T_ys D s.
  Eigen::MatrixXcd LowRankTransfer(double f) const {
    const double w = 2.0 * M_PI * f;
    const Cd jw(0.0, w);
    const int ny_all = static_cast<int>(outputs.size());
    Eigen::MatrixXcd h = (im - (w * w) * iam).cast<Cd>();
    Eigen::MatrixXcd tf = Eigen::MatrixXcd::Zero(ny_all, rank);
    for (const ModalBlock& b : blocks) {
      const Eigen::MatrixXcd hb = BlockTransfer(b, w);
      for (std::size_t r = 0; r < b.outputs.size(); ++r) h.row(b.outputs[r]) += hb.row(r);
      if (b.s_count == 0) continue;
      Eigen::MatrixXcd tb;
      if (b.modal) {
        Eigen::MatrixXcd beta = b.wf;
        for (int r = 0; r < beta.rows(); ++r) beta.row(r) /= (jw - b.lambda(r));
        tb = b.cv * beta + b.df.cast<Cd>();
      } else {
        Eigen::MatrixXcd z = -b.a.cast<Cd>();
        z.diagonal().array() += jw;
        tb = b.cy.cast<Cd>() * z.partialPivLu().solve(b.bf.cast<Cd>().eval()) + b.df.cast<Cd>();
      }
      for (std::size_t r = 0; r < b.outputs.size(); ++r) tf.row(b.outputs[r]).segment(b.s_offset, b.s_count) = tb.row(r);
    }
    const Eigen::MatrixXcd d = PortMatrix(f);
    Eigen::MatrixXcd m = tf.bottomRows(rank) * d;
    m.diagonal().array() += 1.0;
    const Eigen::MatrixXcd s = m.partialPivLu().solve(h.bottomRows(rank));
    return h.topRows(ny_user) - tf.topRows(ny_user) * (d * s);
  }

  // Spectra of the low-rank path. Every block modal: chunks of frequencies in real modal coordinates
  // (RealModalForm), the open-loop outputs and s by real products over the inputs and modes, then per
  // frequency one r x r solve for the forces on s of all components; otherwise one LowRankTransfer per
  // frequency.
  ResponseSpectra LowRankSpectra(const std::vector<double>& f, const InputPsd& input_psd) const {
    const int nf = static_cast<int>(f.size()), ny_all = static_cast<int>(outputs.size());
    ResponseSpectra out;
    out.frequency_Hz = f;
    out.method = method;
    for (int o = 0; o < ny_user; ++o) {
      out.outputs.push_back(model.outputs[outputs[o]].name);
      out.units.push_back(model.outputs[outputs[o]].unit);
    }
    out.psd = Eigen::MatrixXd::Zero(nf, ny_user);
    bool all_real = true;
    for (const ModalBlock& b : blocks) all_real = all_real && b.modal && b.real.ok;
    if (!all_real) {
      for (int c = 0; c < nf; ++c) {
        const double w = 2.0 * M_PI * f[c];
        const Eigen::MatrixXcd h = Transfer(f[c]);
        Eigen::MatrixXcd hk = Eigen::MatrixXcd::Zero(ny_user, kComponents);
        for (int i = 0; i < h.cols(); ++i)
          hk.col(static_cast<int>(model.inputs[i].component)) += h.col(i) * std::exp(Cd(0.0, -w * delay(i)));
        for (int k = 0; k < kComponents; ++k) {
          const double g = input_psd(static_cast<TrackComponent>(k), f[c]);
          if (g != 0.0) out.psd.row(c) += (hk.col(k).cwiseAbs2() * g).transpose();
        }
      }
      for (int o = 0; o < ny_user; ++o) out.rms.push_back(TrapezoidRms(f, out.psd.col(o)));
      return out;
    }
    const int nd = static_cast<int>(distinct_delay.size());
    std::vector<double> resolvent_scratch;
    std::vector<RowMatrix> res(blocks.size()), tyf(blocks.size());
    RowMatrix e, eb, ejw, g, x, yb, y_open[kComponents], s_open[kComponents];
    Eigen::RowVectorXd psd_of[kComponents];
    bool active[kComponents];
    RowMatrix stiffness, d, m, forces, pivot_inverse;
    Eigen::RowVectorXd t;
    for (int c0 = 0; c0 < nf; c0 += kLowRankChunk) {
      const int nc = std::min(kLowRankChunk, nf - c0);
      Eigen::RowVectorXd w(nc);
      for (int c = 0; c < nc; ++c) w(c) = 2.0 * M_PI * f[c0 + c];
      // Delay factors exp(-jw tau), one row per distinct delay: [Re | Im] over the chunk.
      e.resize(nd, 2 * nc);
      for (int u = 0; u < nd; ++u)
        for (int c = 0; c < nc; ++c) {
          const Cd v = std::polar(1.0, -w(c) * distinct_delay[u]);
          e(u, c) = v.real();
          e(u, nc + c) = v.imag();
        }
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
        ResolventRows(blocks[bi], w, &res[bi], &resolvent_scratch);
        if (blocks[bi].s_count > 0) ChunkProduct(blocks[bi].real.force_outputs, res[bi], &tyf[bi], false);
      }
      int n_active = 0;
      for (int k = 0; k < kComponents; ++k) {
        active[k] = false;
        if (inputs_of[k].empty()) continue;
        psd_of[k].resize(nc);
        for (int c = 0; c < nc; ++c) psd_of[k](c) = input_psd(static_cast<TrackComponent>(k), f[c0 + c]);
        if (psd_of[k].isZero(0.0)) continue;
        active[k] = true;
        ++n_active;
        // Open loop (no port forces): the caller's outputs and s.
        y_open[k].setZero(ny_user, 2 * nc);
        s_open[k].setZero(rank, 2 * nc);
        auto add_row = [&](int o, const auto& row) {
          if (o < ny_user) y_open[k].row(o) += row;
          else s_open[k].row(o - ny_user) += row;
        };
        if (!imk[k].isZero(0.0) || !iamk[k].isZero(0.0)) {
          // Outputs' direct input terms (im - w^2 iam) exp(-jw tau).
          for (std::size_t j = 0; j < inputs_of[k].size(); ++j) {
            const auto ej = e.row(delay_index[inputs_of[k][j]]);
            for (int o = 0; o < ny_all; ++o) {
              if (imk[k](o, j) == 0.0 && iamk[k](o, j) == 0.0) continue;
              const Eigen::ArrayXd a = imk[k](o, j) - w.array().square() * iamk[k](o, j);
              Eigen::RowVectorXd row(2 * nc);
              row.head(nc) = a.transpose() * ej.head(nc).array();
              row.tail(nc) = a.transpose() * ej.tail(nc).array();
              add_row(o, row);
            }
          }
        }
        for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
          const ModalBlock& b = blocks[bi];
          const RealModalForm& rf = b.real;
          const int mk = static_cast<int>(rf.delays[k].size());
          if (mk == 0) continue;
          eb.resize(mk, 2 * nc);
          for (int j = 0; j < mk; ++j) eb.row(j) = e.row(rf.delays[k][j]);
          ChunkProduct(rf.bt[k], eb, &g, false);
          ApplyResolvent(rf, res[bi], g, &x);
          ChunkProduct(rf.c, x, &yb, false);
          ChunkProduct(rf.dt[k], eb, &yb, true);
          if (rf.d1[k].cols() > 0) {
            // jw exp(-jw tau) = -w Im + j w Re.
            ejw.resize(mk, 2 * nc);
            ejw.leftCols(nc) = -(eb.rightCols(nc).array().rowwise() * w.array()).matrix();
            ejw.rightCols(nc) = (eb.leftCols(nc).array().rowwise() * w.array()).matrix();
            ChunkProduct(rf.d1[k], ejw, &yb, true);
          }
          for (std::size_t r = 0; r < b.outputs.size(); ++r) add_row(b.outputs[r], yb.row(r));
        }
      }
      if (n_active == 0) continue;
      // Per frequency, vectorized over the chunk: D(f) from the ports' stiffness, M = I + T_ss D, s =
      // M^-1 s_open for every component (in place), forces -D s and the outputs y = y_open + T_ys forces.
      stiffness.resize(port_stiffness.size(), 2 * nc);
      if (shared_grid) {
        for (int c = 0; c < nc; ++c) {
          const DescribingFunction::GridPosition at = shared_grid->Locate(f[c0 + c]);
          for (std::size_t p = 0; p < port_blends.size(); ++p) {
            const Cd k = port_blends[p]->At(at);
            stiffness(p, c) = k.real();
            stiffness(p, nc + c) = k.imag();
          }
        }
      } else {
        for (std::size_t p = 0; p < port_stiffness.size(); ++p)
          for (int c = 0; c < nc; ++c) {
            const Cd k = port_stiffness[p](f[c0 + c]);
            stiffness(p, c) = k.real();
            stiffness(p, nc + c) = k.imag();
          }
      }
      ChunkProduct(port_products, stiffness, &d, false);
      m.setZero(rank * rank, 2 * nc);
      t.resize(2 * nc);
      for (int i = 0; i < rank; ++i) m.row(i * rank + i).head(nc).array() += 1.0;
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
        const ModalBlock& b = blocks[bi];
        const int ny_b = static_cast<int>(b.outputs.size());
        for (int i = 0; i < b.s_count; ++i)
          for (int l = 0; l < b.s_count; ++l) {
            t = tyf[bi].row(b.s_rows[i] + ny_b * l);
            t.head(nc).array() += b.df(b.s_rows[i], l);
            const int gi = b.s_offset + i, gl = b.s_offset + l;
            for (int j = 0; j < rank; ++j) MulAdd(nc, t.data(), d.row(SymmetricRow(gl, j)).data(), m.row(gi * rank + j).data());
          }
      }
      std::vector<double*> rhs;
      for (int k = 0; k < kComponents; ++k)
        if (active[k]) rhs.push_back(s_open[k].data());
      SolveInPlace(rank, nc, m.data(), rhs, &pivot_inverse);
      for (int k = 0; k < kComponents; ++k) {
        if (!active[k]) continue;
        forces.setZero(rank, 2 * nc);
        for (int i = 0; i < rank; ++i)
          for (int j = 0; j < rank; ++j) MulAdd(nc, d.row(SymmetricRow(i, j)).data(), s_open[k].row(j).data(), forces.row(i).data());
        forces = -forces;
        for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
          const ModalBlock& b = blocks[bi];
          const int ny_b = static_cast<int>(b.outputs.size());
          for (int r = 0; r < ny_b; ++r) {
            const int o = b.outputs[r];
            if (o >= ny_user) continue;
            for (int l = 0; l < b.s_count; ++l) {
              MulAdd(nc, tyf[bi].row(r + ny_b * l).data(), forces.row(b.s_offset + l).data(), y_open[k].row(o).data());
              y_open[k].row(o) += b.df(r, l) * forces.row(b.s_offset + l);
            }
          }
        }
        for (int o = 0; o < ny_user; ++o) {
          const auto y = y_open[k].row(o);
          out.psd.col(o).segment(c0, nc).array() +=
              (y.head(nc).array().square() + y.tail(nc).array().square()).transpose() * psd_of[k].transpose().array();
        }
      }
    }
    for (int o = 0; o < ny_user; ++o) out.rms.push_back(TrapezoidRms(f, out.psd.col(o)));
    return out;
  }

  Eigen::MatrixXcd Transfer(double f) const {
    const double w = 2.0 * M_PI * f;
    if (low_rank) return LowRankTransfer(f);
    if (method == ResponseMethod::kDirect) {
      DirectWorkspace ws;
      return DirectTransfer(w, &ws);
    }
    Eigen::MatrixXcd h = (im - (w * w) * iam).cast<Cd>();
    for (const ModalBlock& b : blocks) {
      const Eigen::MatrixXcd hb = BlockTransfer(b, w);
      for (std::size_t r = 0; r < b.outputs.size(); ++r) h.row(b.outputs[r]) += hb.row(r);
    }
    return h;
  }
};

std::vector<double> FrequencyGrid(double f_min, double f_max, double df) {
  if (!(df > 0.0) || !(f_max >= f_min) || !(f_min >= 0.0))
    throw InputError("frequency grid " + FormatNumber(f_min) + ".." + FormatNumber(f_max) + " step " +
                     FormatNumber(df) + " Hz: needs 0 <= f_min <= f_max and df > 0");
  const long count = static_cast<long>(std::floor((f_max - f_min) / df + 1e-9)) + 1;
  std::vector<double> f(count);
  for (long i = 0; i < count; ++i) f[i] = f_min + i * df;
  return f;
}

int ResponseSpectra::OutputIndex(const std::string& name) const {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    if (outputs[i] == name) return static_cast<int>(i);
  return -1;
}

FrequencyResponse::FrequencyResponse(const LinearTrainModel& model, const std::vector<int>& outputs,
                                     ResponseMethod method)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  bool describing = false, describing_input = false;
  for (const Port& p : model.ports) {
    describing = describing || static_cast<bool>(p.dynamic_stiffness);
    describing_input = describing_input || (p.dynamic_stiffness && !p.g.isZero(0.0));
  }
  if (method == ResponseMethod::kModalLowRank)
    method = !describing ? ResponseMethod::kModal : describing_input ? ResponseMethod::kDirect : method;
  if (method == ResponseMethod::kModalLowRank) {
    s.low_rank = true;
    s.InitLowRank(model, outputs);
  } else {
    s.model = model;
    s.outputs = outputs;
  }
  const int n = s.model.DofCount(), m = s.model.InputCount(), ny = static_cast<int>(s.outputs.size());
  s.method = method == ResponseMethod::kAuto ? (describing ? ResponseMethod::kDirect : ResponseMethod::kModal) : method;
  PNEUSHIELD_CHECK(!(s.method == ResponseMethod::kModal && describing))
      << "the modal path cannot use ports' describing functions";
  s.acc = Eigen::MatrixXd::Zero(ny, n);
  s.disp = Eigen::MatrixXd::Zero(ny, n);
  s.im = Eigen::MatrixXd::Zero(ny, m);
  s.iam = Eigen::MatrixXd::Zero(ny, m);
  for (int o = 0; o < ny; ++o) {
    PNEUSHIELD_CHECK(s.outputs[o] >= 0 && s.outputs[o] < static_cast<int>(s.model.outputs.size())) << "output " << s.outputs[o];
    const OutputChannel& ch = s.model.outputs[s.outputs[o]];
    if (ch.acceleration_map.size()) s.acc.row(o) = ch.acceleration_map;
    if (ch.displacement_map.size()) s.disp.row(o) = ch.displacement_map;
    if (ch.input_map.size()) s.im.row(o) = ch.input_map;
    if (ch.input_acceleration_map.size()) s.iam.row(o) = ch.input_acceleration_map;
  }
  s.delay.resize(m);
  for (int i = 0; i < m; ++i) {
    s.delay(i) = s.model.InputDelay(i);
    s.inputs_of[static_cast<int>(s.model.inputs[i].component)].push_back(i);
  }
  for (int k = 0; k < kComponents; ++k) {
    s.imk[k] = s.Columns(s.im, k);
    s.iamk[k] = s.Columns(s.iam, k);
  }
  if (s.method == ResponseMethod::kModal || s.low_rank) s.BuildModal();
}

FrequencyResponse::~FrequencyResponse() = default;
FrequencyResponse::FrequencyResponse(FrequencyResponse&&) noexcept = default;
FrequencyResponse& FrequencyResponse::operator=(FrequencyResponse&&) noexcept = default;

ResponseMethod FrequencyResponse::method() const { return impl_->method; }

Eigen::MatrixXcd FrequencyResponse::Transfer(double f) const { return impl_->Transfer(f); }

Eigen::MatrixXcd FrequencyResponse::ComponentTransfer(double f) const { return impl_->ComponentSum(impl_->Transfer(f), f); }

ResponseSpectra FrequencyResponse::Spectra(const std::vector<double>& f, const InputPsd& input_psd) const {
  const Impl& s = *impl_;
  if (s.low_rank) return s.LowRankSpectra(f, input_psd);
  const int ny = static_cast<int>(s.outputs.size()), nf = static_cast<int>(f.size());
  ResponseSpectra out;
  out.frequency_Hz = f;
  out.method = s.method;
  for (int o : s.outputs) {
    out.outputs.push_back(s.model.outputs[o].name);
    out.units.push_back(s.model.outputs[o].unit);
  }
  out.psd = Eigen::MatrixXd::Zero(nf, ny);
  Eigen::MatrixXcd e2, beta, hb, h;  // workspaces, reused over chunks
  Impl::DirectWorkspace direct;
  std::vector<Eigen::MatrixXcd> resolvent(s.blocks.size());  for (int c0 = 0; c0 < nf; c0 += kChunk) {
    const int nc = std::min(kChunk, nf - c0);
    Eigen::RowVectorXd w(nc);
    for (int c = 0; c < nc; ++c) w(c) = 2.0 * M_PI * f[c0 + c];
    const Eigen::RowVectorXcd jw = Eigen::RowVectorXcd(w.cast<Cd>()) * Cd(0.0, 1.0);
    if (s.method == ResponseMethod::kDirect) {
      // One dense solve per frequency for all components.
      for (int c = 0; c < nc; ++c) {
        const Eigen::MatrixXcd hk = s.ComponentSum(s.DirectTransfer(w(c), &direct), f[c0 + c]);
        for (int k = 0; k < kComponents; ++k) {
          const double g = input_psd(static_cast<TrackComponent>(k), f[c0 + c]);
          if (g != 0.0) out.psd.row(c0 + c) += (hk.col(k).cwiseAbs2() * g).transpose();
        }
      }
      continue;
    }
    // Modal resolvents per block (N x nc), shared by the components.
    if (s.method == ResponseMethod::kModal) {
      for (std::size_t bi = 0; bi < s.blocks.size(); ++bi)
        if (s.blocks[bi].modal) ModalResolvent(s.blocks[bi], w, &resolvent[bi]);
    }
    for (int k = 0; k < kComponents; ++k) {
      const auto& idx = s.inputs_of[k];
      if (idx.empty()) continue;
      Eigen::RowVectorXd g(nc);
      for (int c = 0; c < nc; ++c) g(c) = input_psd(static_cast<TrackComponent>(k), f[c0 + c]);
      if (g.isZero(0.0)) continue;
      {
        // e: delays exp(-jw tau_j); e2 = [e; jw e] so that u and u' terms are one product.
        const int mk = static_cast<int>(idx.size());
        e2.resize(2 * mk, nc);
        for (int j = 0; j < mk; ++j)
          for (int c = 0; c < nc; ++c) {
            const Cd v = std::polar(1.0, -w(c) * s.delay(idx[j]));
            e2(j, c) = v;
            e2(mk + j, c) = jw(c) * v;
          }
        const auto e = e2.topRows(mk);
        h.resize(ny, nc);
        h.noalias() = s.imk[k].cast<Cd>() * e;
        hb.resize(ny, nc);
        hb.noalias() = s.iamk[k].cast<Cd>() * e;
        for (int c = 0; c < nc; ++c) h.col(c) -= (w(c) * w(c)) * hb.col(c);
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
          const ModalBlock& b = s.blocks[bi];
          if (!b.excited[k]) continue;
          if (b.modal) {
            beta.resize(b.lambda.size(), nc);
            beta.noalias() = b.wt[k] * e;
            beta.array() *= resolvent[bi].array();
            hb.resize(b.outputs.size(), nc);
            hb.noalias() = b.cv * beta;
            hb.noalias() += b.dt[k] * e;
            if (b.has_d1[k]) hb.noalias() += b.d1k[k].cast<Cd>() * e2.bottomRows(mk);
          } else {
            hb.resize(b.outputs.size(), nc);
            for (int c = 0; c < nc; ++c) {
              const Eigen::MatrixXcd t = s.BlockTransfer(b, w(c));
              Eigen::VectorXcd col = Eigen::VectorXcd::Zero(b.outputs.size());
              for (int j = 0; j < mk; ++j) col += t.col(idx[j]) * e2(j, c);
              hb.col(c) = col;
            }
          }
          for (std::size_t r = 0; r < b.outputs.size(); ++r) h.row(b.outputs[r]) += hb.row(r);
        }
      }
      out.psd.middleRows(c0, nc) += (h.cwiseAbs2().array().rowwise() * g.array()).matrix().transpose();
    }
  }
  for (int o = 0; o < ny; ++o) out.rms.push_back(TrapezoidRms(f, out.psd.col(o)));
  return out;
}

ResponseSpectra ComputeResponseSpectra(const LinearTrainModel& model, const std::vector<std::string>& outputs,
                                       const std::vector<double>& f, const InputPsd& input_psd,
                                       ResponseMethod method) {
  std::vector<int> idx;
  for (const std::string& name : outputs) {
    const int i = model.OutputIndex(name);
    if (i < 0) throw InputError("output \"" + name + "\": no such output of the train model");
    idx.push_back(i);
  }
  return FrequencyResponse(model, idx, method).Spectra(f, input_psd);
}

double TrapezoidRms(const std::vector<double>& f, const Eigen::VectorXd& psd) {
  PNEUSHIELD_CHECK(static_cast<int>(f.size()) == psd.size()) << f.size() << " vs " << psd.size();
  double sum = 0.0;
  for (std::size_t i = 1; i < f.size(); ++i) sum += 0.5 * (psd(i) + psd(i - 1)) * (f[i] - f[i - 1]);
  return std::sqrt(sum);
}

Transmissibility TransmissibilityOf(const ResponseSpectra& s, const std::string& numerator,
                                    const std::string& denominator, const std::string& label) {
  const int a = s.OutputIndex(numerator), b = s.OutputIndex(denominator);
  if (a < 0 || b < 0)
    throw InputError("transmissibility " + numerator + " / " + denominator + ": both outputs must be in the spectra");
  Transmissibility t;
  t.label = label;
  t.numerator = numerator;
  t.denominator = denominator;
  for (int i = 0; i < s.psd.rows(); ++i) {
    const double r = s.psd(i, b) > 0.0 ? s.psd(i, a) / s.psd(i, b) : std::nan("");
    t.psd_ratio.push_back(r);
    t.amplitude_ratio.push_back(std::sqrt(r));
  }
  return t;
}

std::vector<TransmissibilityPair> DefaultTransmissibilityPairs(const LinearTrainModel& model) {
  // By role: each bogie frame, its car's leading wheelset on that bogie and the floor above it.
  std::vector<TransmissibilityPair> pairs;
  auto output = [&](int car, OutputPosition position, int index, Axis axis) {
    OutputRole role;
    role.car = car;
    role.quantity = OutputQuantity::kAcceleration;
    role.direction = axis;
    role.position = position;
    role.index = index;
    const int o = model.FindOutput(role);
    return o < 0 ? std::string() : model.outputs[static_cast<std::size_t>(o)].name;
  };
  for (int body : model.BodiesOf(BodyKind::kBogieFrame)) {
    const Body& frame = model.bodies[static_cast<std::size_t>(body)];
    const int car = frame.role.car, b = frame.role.index;
    for (bool primary : {true, false})
      for (Axis axis : {Axis::kY, Axis::kZ}) {
        const std::string bogie = output(car, OutputPosition::kBogieFrame, b, axis);
        const std::string other = primary ? output(car, OutputPosition::kAxlebox, 2 * b - 1, axis)
                                          : output(car, OutputPosition::kFloorAboveBogie, b, axis);
        if (bogie.empty() || other.empty()) continue;
        const std::string label =
            frame.name + (primary ? ".primary_" : ".secondary_") + (axis == Axis::kY ? "lateral" : "vertical");
        if (primary) pairs.push_back({label, bogie, other});
        else pairs.push_back({label, other, bogie});
      }
  }
  return pairs;
}

}  // namespace pneushield::vehicle
