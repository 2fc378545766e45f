#include "pneushield/vehicle/frequency_response.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/eigen_analysis.hpp"

namespace pneushield::vehicle {
namespace {

using Cd = std::complex<double>;
constexpr int kComponents = 3;
constexpr int kChunk = 256;  // frequencies per dense product

// Below this reciprocal condition of the eigenvector matrix the modal path is not trusted for a block.
constexpr double kMinEigenvectorRcond = 1e-12;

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
  // feed-through of them; ot: rows j + s_count*l of cs diag(.) wf flattened, for T_ss in one product.
  int s_offset = 0, s_count = 0;
  std::vector<int> s_rows;
  Eigen::MatrixXcd wf, ot;
  Eigen::MatrixXd bf, df;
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


// The modal resolvents 1/(jw - lambda) of a block at the angular frequencies w (N x w.size()), in real
// arithmetic: std::complex division is slow and its overflow guards are not needed here.
void ModalResolvent(const ModalBlock& b, const Eigen::RowVectorXd& w, Eigen::MatrixXcd* r) {
  const Eigen::ArrayXd re = -b.lambda.real().array(), li = b.lambda.imag().array();
  r->resize(b.lambda.size(), w.size());
  for (int c = 0; c < w.size(); ++c) {
    const Eigen::ArrayXd imag = w(c) - li;
    const Eigen::ArrayXd inv = (re.square() + imag.square()).inverse();
    r->col(c).real() = (re * inv).matrix();
    r->col(c).imag() = (-imag * inv).matrix();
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
  std::vector<Eigen::MatrixXd> port_outer;  // coef_p coef_p^T
  std::vector<DeflectionBasis> bases;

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

  void BuildModal() {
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
      for (int k = 0; k < kComponents; ++k) {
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
          if (mb.modal) {
            mb.wf = lu.solve(mb.bf.cast<Cd>());
            mb.ot.resize(rb * rb, N);
            for (int j = 0; j < rb; ++j)
              for (int l = 0; l < rb; ++l)
                mb.ot.row(j + rb * l) = mb.cv.row(mb.s_rows[j]).cwiseProduct(mb.wf.col(l).transpose());
          }
        }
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

  Eigen::MatrixXcd DirectTransfer(double w) const {
    const int n = model.DofCount();
    const Cd jw(0.0, w);
    Eigen::MatrixXcd z = (-w * w) * model.M.cast<Cd>() + jw * model.C.cast<Cd>() + model.K.cast<Cd>();
    Eigen::MatrixXcd rhs = model.F0.cast<Cd>() + jw * model.F1.cast<Cd>();
    for (const Port& p : model.ports) {
      const Cd k = p.dynamic_stiffness ? p.dynamic_stiffness(w / (2.0 * M_PI)) : p.linear.DynamicStiffness(w);
      z.noalias() += k * (p.a * p.a.transpose()).cast<Cd>();
      if (!p.g.isZero(0.0)) rhs.noalias() -= k * (p.a * p.g.transpose()).cast<Cd>();
    }
    const Eigen::MatrixXcd q = z.partialPivLu().solve(rhs);
    (void)n;
    return (disp.cast<Cd>() - (w * w) * acc.cast<Cd>()) * q + (im - (w * w) * iam).cast<Cd>();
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

  // Spectra of the low-rank path. Every block modal: chunks of frequencies as the modal path, with the
  // forces on s from one r x r solve per frequency folded into the modal amplitudes before the output
  // products; otherwise one LowRankTransfer per frequency.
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
    bool all_modal = true;
    for (const ModalBlock& b : blocks) all_modal = all_modal && b.modal;
    if (!all_modal) {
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
    std::vector<Eigen::MatrixXcd> resolvent(blocks.size()), beta(blocks.size());
    std::vector<Eigen::MatrixXcd> d(kChunk);
    std::vector<Eigen::PartialPivLU<Eigen::MatrixXcd>> lu(kChunk);
    Eigen::MatrixXcd e2, h, hb, t, s_open(rank, kChunk), forces(rank, kChunk), tss(rank, rank);
    for (int c0 = 0; c0 < nf; c0 += kChunk) {
      const int nc = std::min(kChunk, nf - c0);
      Eigen::RowVectorXd w(nc);
      for (int c = 0; c < nc; ++c) w(c) = 2.0 * M_PI * f[c0 + c];
      const Eigen::RowVectorXcd jw = Eigen::RowVectorXcd(w.cast<Cd>()) * Cd(0.0, 1.0);
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) ModalResolvent(blocks[bi], w, &resolvent[bi]);
      // Per frequency: D(f), T_ss (block diagonal) and the LU of I + T_ss D, shared by the components.
      std::vector<Eigen::MatrixXcd> tss_blocks(blocks.size());
      for (std::size_t bi = 0; bi < blocks.size(); ++bi)
        if (blocks[bi].s_count > 0) tss_blocks[bi] = blocks[bi].ot * resolvent[bi];
      for (int c = 0; c < nc; ++c) {
        d[c] = PortMatrix(f[c0 + c]);
        tss.setZero();
        for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
          const ModalBlock& b = blocks[bi];
          for (int j = 0; j < b.s_count; ++j)
            for (int l = 0; l < b.s_count; ++l)
              tss(b.s_offset + j, b.s_offset + l) = tss_blocks[bi](j + b.s_count * l, c) + b.df(b.s_rows[j], l);
        }
        Eigen::MatrixXcd m = tss * d[c];
        m.diagonal().array() += 1.0;
        lu[c].compute(m);
      }
      for (int k = 0; k < kComponents; ++k) {
        const auto& idx = inputs_of[k];
        if (idx.empty()) continue;
        Eigen::RowVectorXd g(nc);
        for (int c = 0; c < nc; ++c) g(c) = input_psd(static_cast<TrackComponent>(k), f[c0 + c]);
        if (g.isZero(0.0)) continue;
        const int mk = static_cast<int>(idx.size());
        e2.resize(2 * mk, nc);
        for (int j = 0; j < mk; ++j)
          for (int c = 0; c < nc; ++c) {
            const Cd v = std::polar(1.0, -w(c) * delay(idx[j]));
            e2(j, c) = v;
            e2(mk + j, c) = jw(c) * v;
          }
        const auto e = e2.topRows(mk);
        h.resize(ny_all, nc);
        h.noalias() = imk[k].cast<Cd>() * e;
        hb.resize(ny_all, nc);
        hb.noalias() = iamk[k].cast<Cd>() * e;
        for (int c = 0; c < nc; ++c) h.col(c) -= (w(c) * w(c)) * hb.col(c);
        // Open-loop modal amplitudes and s.
        s_open.leftCols(nc) = h.bottomRows(rank);
        for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
          const ModalBlock& b = blocks[bi];
          beta[bi].setZero(b.lambda.size(), nc);
          if (b.excited[k]) {
            beta[bi].noalias() = b.wt[k] * e;
            beta[bi].array() *= resolvent[bi].array();
          }
          if (b.s_count == 0 || !b.excited[k]) continue;
          for (int j = 0; j < b.s_count; ++j) {
            const int r = b.s_rows[j];
            Eigen::RowVectorXcd row = b.cv.row(r) * beta[bi] + b.dt[k].row(r) * e;
            if (b.has_d1[k]) row.noalias() += b.d1k[k].row(r).cast<Cd>() * e2.bottomRows(mk);
            s_open.row(b.s_offset + j).head(nc) += row;
          }
        }
        for (int c = 0; c < nc; ++c) forces.col(c) = -(d[c] * lu[c].solve(s_open.col(c)));
        for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
          const ModalBlock& b = blocks[bi];
          if (!b.excited[k] && b.s_count == 0) continue;
          const auto fb = forces.block(b.s_offset, 0, b.s_count, nc);
          if (b.s_count > 0) {
            t.resize(b.lambda.size(), nc);
            t.noalias() = b.wf * fb;
            beta[bi].array() += t.array() * resolvent[bi].array();
          }
          hb.resize(b.outputs.size(), nc);
          hb.noalias() = b.cv * beta[bi];
          if (b.excited[k]) {
            hb.noalias() += b.dt[k] * e;
            if (b.has_d1[k]) hb.noalias() += b.d1k[k].cast<Cd>() * e2.bottomRows(mk);
          }
          if (b.s_count > 0) hb.noalias() += b.df.cast<Cd>() * fb;
          for (std::size_t r = 0; r < b.outputs.size(); ++r) h.row(b.outputs[r]) += hb.row(r);
        }
        out.psd.middleRows(c0, nc) +=
            (h.topRows(ny_user).cwiseAbs2().array().rowwise() * g.array()).matrix().transpose();
      }
    }
    for (int o = 0; o < ny_user; ++o) out.rms.push_back(TrapezoidRms(f, out.psd.col(o)));
    return out;
  }

  Eigen::MatrixXcd Transfer(double f) const {
    const double w = 2.0 * M_PI * f;
    if (low_rank) return LowRankTransfer(f);
    if (method == ResponseMethod::kDirect) return DirectTransfer(w);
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

Eigen::MatrixXcd FrequencyResponse::ComponentTransfer(double f) const {
  const Impl& s = *impl_;
  const Eigen::MatrixXcd h = s.Transfer(f);
  const double w = 2.0 * M_PI * f;
  Eigen::MatrixXcd out = Eigen::MatrixXcd::Zero(h.rows(), kComponents);
  for (int i = 0; i < h.cols(); ++i)
    out.col(static_cast<int>(s.model.inputs[i].component)) += h.col(i) * std::exp(Cd(0.0, -w * s.delay(i)));
  return out;
}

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
  std::vector<Eigen::MatrixXcd> resolvent(s.blocks.size());  for (int c0 = 0; c0 < nf; c0 += kChunk) {
    const int nc = std::min(kChunk, nf - c0);
    Eigen::RowVectorXd w(nc);
    for (int c = 0; c < nc; ++c) w(c) = 2.0 * M_PI * f[c0 + c];
    const Eigen::RowVectorXcd jw = Eigen::RowVectorXcd(w.cast<Cd>()) * Cd(0.0, 1.0);
    if (s.method == ResponseMethod::kDirect) {
      // One dense solve per frequency for all components.
      for (int c = 0; c < nc; ++c) {
        const Eigen::MatrixXcd hk = ComponentTransfer(f[c0 + c]);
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
