#include "saunter/analysis/metastability_chain.hpp"

#include "saunter/analysis/mfpt_extrapolation.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <limits>
#include <sstream>
#include <unordered_set>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <utility>

#include "detail/sparse_graph.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/section_bytes.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/message_channel.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parallel.hpp"

namespace saunter::analysis {

namespace {

std::string text(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr double kInf = std::numeric_limits<double>::infinity();
// Cells per parallel work item: a few hundred steps per item against ~0.1 us of loop overhead.
constexpr long kCellsPerItem = 64;
constexpr double kMaxResolvedSteps = 1e12;
constexpr double kResidualFloor = 64 * std::numeric_limits<double>::epsilon();

}  // namespace

// ---- MeshBox ------------------------------------------------------------------------------------

long MeshBox::cell_count() const {
  long n = cells.empty() ? 0 : 1;
  for (long c : cells) n *= c;
  return n;
}

long MeshBox::cell(const long* index) const {
  long c = 0;
  for (int k = dim() - 1; k >= 0; --k) c = c * cells[static_cast<std::size_t>(k)] + index[k];
  return c;
}

void MeshBox::index(long cell, long* index) const {
  for (int k = 0; k < dim(); ++k) {
    index[k] = cell % cells[static_cast<std::size_t>(k)];
    cell /= cells[static_cast<std::size_t>(k)];
  }
}

StateVector MeshBox::point(long c, const double* u) const {
  long idx[3] = {0, 0, 0};
  index(c, idx);
  StateVector s(dim());
  for (int k = 0; k < dim(); ++k) s[k] = lo[k] + width(k) * (static_cast<double>(idx[k]) + u[k]);
  return s;
}

StateVector MeshBox::centre(long c) const {
  const double half[3] = {0.5, 0.5, 0.5};
  return point(c, half);
}

std::optional<long> MeshBox::locate(const StateVector& s) const {
  if (s.size() != dim()) return std::nullopt;
  long idx[3] = {0, 0, 0};
  for (int k = 0; k < dim(); ++k) {
    if (!std::isfinite(s[k]) || s[k] < lo[k] || s[k] >= hi[k]) return std::nullopt;
    const long n = cells[static_cast<std::size_t>(k)];
    idx[k] = std::min(n - 1, static_cast<long>((s[k] - lo[k]) / width(k)));
  }
  return cell(idx);
}

MeshBox MeshBox::refined(long factor) const {
  MeshBox m = *this;
  for (long& c : m.cells) c *= factor;
  return m;
}

void MeshBox::validate(double max_cells) const {
  require_option(dim() >= 1 && dim() <= 3, "mesh.cells", std::to_string(dim()) + " coordinates",
                 "must give cells for 1 to 3 section coordinates");
  double total = 1.0;
  for (long c : cells) {
    require_option(c >= 1, "mesh.cells", std::to_string(c), "must be >= 1 per coordinate");
    total *= static_cast<double>(c);
  }
  require_option(total <= max_cells, "mesh.cells", text(total) + " cells",
                 "must be at most " + text(max_cells) + " cells in all");
  require_option(lo.size() == dim(), "mesh.lo", std::to_string(lo.size()) + " values",
                 "must have one value per coordinate of {mesh.cells}");
  require_option(hi.size() == dim(), "mesh.hi", std::to_string(hi.size()) + " values",
                 "must have one value per coordinate of {mesh.cells}");
  for (int k = 0; k < dim(); ++k) {
    require_option(std::isfinite(lo[k]), "mesh.lo", text(lo[k]), "must be finite");
    require_option(std::isfinite(hi[k]) && hi[k] > lo[k], "mesh.hi", text(hi[k]), "must be finite and above {mesh.lo}");
  }
}

// ---- steppers -----------------------------------------------------------------------------------

namespace {

class PointwiseStepper final : public ChainStepper {
 public:
  explicit PointwiseStepper(std::shared_ptr<const std::function<std::optional<StateVector>(const StateVector&, double)>> f)
      : f_(std::move(f)) {}
  void step(const std::vector<StateVector>& starts, const std::vector<double>& slopes,
            std::vector<std::optional<StateVector>>& images) override {
    images.resize(starts.size());
    for (std::size_t i = 0; i < starts.size(); ++i) images[i] = (*f_)(starts[i], slopes[i]);
  }

 private:
  std::shared_ptr<const std::function<std::optional<StateVector>(const StateVector&, double)>> f_;
};

class StepMapStepper final : public ChainStepper {
 public:
  StepMapStepper(const ModelPtr& model, const IntegratorOptions& opt, const Controller& ctl)
      : map_(model, opt), ctl_(ctl.clone()) {}
  void step(const std::vector<StateVector>& starts, const std::vector<double>& slopes,
            std::vector<std::optional<StateVector>>& images) override {
    images.assign(starts.size(), std::nullopt);
    const WalkerModel& model = map_.model();
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (model.invalid_start(starts[i], slopes[i])) continue;
      const StepResult r = map_.step(starts[i], slopes[i], *ctl_);
      // A next state the model would not start from ends the walk, as in the cell mappings.
      if (r.walked() && !model.invalid_start(r.section, slopes[i])) images[i] = r.section;
    }
  }

 private:
  StepMap map_;
  std::unique_ptr<Controller> ctl_;
};

}  // namespace

ChainStepperFactory pointwise_stepper(std::function<std::optional<StateVector>(const StateVector&, double)> step) {
  auto f = std::make_shared<const std::function<std::optional<StateVector>(const StateVector&, double)>>(std::move(step));
  return [f] { return std::make_unique<PointwiseStepper>(f); };
}

ChainStepperFactory step_map_stepper(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& controller) {
  std::shared_ptr<const Controller> proto(controller.clone());
  return [model, integrator, proto] { return std::make_unique<StepMapStepper>(model, integrator, *proto); };
}

// ---- options ------------------------------------------------------------------------------------

namespace {
// Bytes of one cell's transitions before duplicates merge.
double bytes_per_cell(const MetastabilityChainOptions& o) {
  double per_cell = static_cast<double>(o.slopes.size());
  for (int k = 0; k < o.mesh.dim(); ++k) per_cell *= static_cast<double>(o.samples);
  return per_cell * static_cast<double>(sizeof(long) + sizeof(double));
}
constexpr double kMaxLatticeCells = 4.6e18;  // 2^62: a reachable mesh's cell numbers stay in a long
}  // namespace

double MetastabilityChainOptions::memory_estimate() const {
  double cells = 1.0;
  for (long c : mesh.cells) cells *= static_cast<double>(c);
  if (reach_from) cells = std::min(cells, static_cast<double>(max_cells));
  return cells * bytes_per_cell(*this);
}

void MetastabilityChainOptions::validate() const {
  mesh.validate(reach_from ? kMaxLatticeCells : 1e9);
  if (reach_from)
    require_option(reach_from->size() == mesh.dim() && mesh.locate(*reach_from).has_value(), "reach_from", "",
                   "must be a finite section state inside {mesh.lo} .. {mesh.hi}");
  require_option(max_cells >= 1, "max_cells", std::to_string(max_cells), "must be >= 1");
  require_option(!slopes.empty(), "slopes", "", "must have at least one terrain node");
  require_option(weights.size() == slopes.size(), "weights", std::to_string(weights.size()) + " values",
                 "must have one weight per slope of {slopes} (" + std::to_string(slopes.size()) + ")");
  double sum = 0.0;
  for (std::size_t j = 0; j < slopes.size(); ++j) {
    require_option(std::isfinite(slopes[j]), "slopes", text(slopes[j]), "must be finite");
    require_option(std::isfinite(weights[j]) && weights[j] >= 0.0, "weights", text(weights[j]), "must be finite and >= 0");
    sum += weights[j];
  }
  require_option(std::abs(sum - 1.0) <= 1e-9, "weights", "sum " + text(sum), "must sum to 1 (within 1e-9)");
  require_option(samples >= 1 && samples <= 16, "samples", std::to_string(samples), "must be in [1, 16]");
  require_option(threads >= 0, "threads", std::to_string(threads), "must be >= 0 (0 = all cores)");
  require_option(std::isfinite(max_memory) && max_memory > 0.0, "max_memory", text(max_memory), "must be > 0 bytes");
  const double need = memory_estimate();
  require_option(reach_from || need <= max_memory, "max_memory", text(max_memory),
                 "is below the " + text(need) + " bytes the chain's transitions need (" +
                     std::to_string(mesh.cell_count()) + " cells x " + std::to_string(slopes.size()) + " nodes x " +
                     std::to_string(samples) + "^" + std::to_string(mesh.dim()) + " samples x 16 bytes)");
  require_option(max_iterations >= 1 && max_iterations <= 100000, "max_iterations", std::to_string(max_iterations),
                 "must be in [1, 100000]");
  require_option(eigen_tol > 0.0 && eigen_tol < 1.0, "eigen_tol", text(eigen_tol), "must be in (0, 1)");
}

std::optional<long> MetastabilityChain::state_of(const StateVector& s) const {
  const auto c = mesh.locate(s);
  if (!c || lattice.empty()) return c;
  const auto it = std::lower_bound(lattice.begin(), lattice.end(), *c);
  if (it == lattice.end() || *it != *c) return std::nullopt;
  return static_cast<long>(it - lattice.begin());
}

std::optional<double> MetastabilityChain::mfpt_from(const StateVector& start) const {
  const auto i = state_of(start);
  if (!i) return std::nullopt;
  return steps_to_fall[static_cast<std::size_t>(*i)];
}

// ---- the chain ----------------------------------------------------------------------------------

namespace {

// The transitions of a block of cells, in the chain's compressed form.
struct Block {
  std::vector<long> count, to;  // count: transitions per cell
  std::vector<double> prob, fall;
};

// The transitions of cells cell(first) .. cell(last - 1), targets as mesh cell numbers.
template <class CellOf>
Block step_block(const MetastabilityChainOptions& opt, long first, long last, const CellOf& cell_of, ChainStepper& stepper) {
  const MeshBox& mesh = opt.mesh;
  const int d = mesh.dim();
  const long k = opt.samples;
  long per_cell = 1;
  for (int i = 0; i < d; ++i) per_cell *= k;
  const long nodes = static_cast<long>(opt.slopes.size());
  // Points in the order cell, sample, node; every weight is a node's weight over the samples.
  std::vector<StateVector> starts;
  std::vector<double> slopes;
  starts.reserve(static_cast<std::size_t>((last - first) * per_cell * nodes));
  slopes.reserve(starts.capacity());
  for (long c = first; c < last; ++c)
    for (long q = 0; q < per_cell; ++q) {
      double u[3] = {0.5, 0.5, 0.5};
      long r = q;
      for (int i = 0; i < d; ++i, r /= k) u[i] = (static_cast<double>(r % k) + 0.5) / static_cast<double>(k);
      const StateVector s = mesh.point(cell_of(c), u);
      for (long j = 0; j < nodes; ++j) {
        starts.push_back(s);
        slopes.push_back(opt.slopes[static_cast<std::size_t>(j)]);
      }
    }
  std::vector<std::optional<StateVector>> images;
  stepper.step(starts, slopes, images);
  if (images.size() != starts.size()) throw std::logic_error("ChainStepper::step returned the wrong number of images");

  Block b;
  b.count.reserve(static_cast<std::size_t>(last - first));
  b.fall.reserve(static_cast<std::size_t>(last - first));
  std::vector<std::pair<long, double>> out;
  const double share = 1.0 / static_cast<double>(per_cell);
  std::size_t p = 0;
  for (long c = first; c < last; ++c) {
    out.clear();
    double fall = 0.0;
    for (long q = 0; q < per_cell; ++q)
      for (long j = 0; j < nodes; ++j, ++p) {
        const double w = opt.weights[static_cast<std::size_t>(j)] * share;
        if (w == 0.0) continue;
        const auto cell = images[p] ? mesh.locate(*images[p]) : std::nullopt;
        if (cell) out.emplace_back(*cell, w);
        else fall += w;
      }
    // Stable: each target's weights are summed in point order, whatever the blocks or threads.
    std::stable_sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    long n = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (n > 0 && b.to.back() == out[i].first) {
        b.prob.back() += out[i].second;
        continue;
      }
      b.to.push_back(out[i].first);
      b.prob.push_back(out[i].second);
      ++n;
    }
    b.count.push_back(n);
    b.fall.push_back(fall);
  }
  return b;
}

// Cells marked in `seed` and every cell from which one of them is reachable (reverse search).
std::vector<char> reaching(const MetastabilityChain& m, std::vector<char> mark) {
  const long n = m.cell_count();
  std::vector<long> rptr(static_cast<std::size_t>(n) + 1, 0), rsrc(m.to.size());
  for (long t : m.to) ++rptr[static_cast<std::size_t>(t) + 1];
  for (long i = 0; i < n; ++i) rptr[static_cast<std::size_t>(i) + 1] += rptr[static_cast<std::size_t>(i)];
  std::vector<long> fill(rptr.begin(), rptr.end() - 1);
  for (long i = 0; i < n; ++i)
    for (long k = m.ptr[static_cast<std::size_t>(i)]; k < m.ptr[static_cast<std::size_t>(i) + 1]; ++k)
      rsrc[static_cast<std::size_t>(fill[static_cast<std::size_t>(m.to[static_cast<std::size_t>(k)])]++)] = i;
  std::vector<long> stack;
  for (long i = 0; i < n; ++i)
    if (mark[static_cast<std::size_t>(i)]) stack.push_back(i);
  while (!stack.empty()) {
    const long j = stack.back();
    stack.pop_back();
    for (long k = rptr[static_cast<std::size_t>(j)]; k < rptr[static_cast<std::size_t>(j) + 1]; ++k) {
      const long i = rsrc[static_cast<std::size_t>(k)];
      if (!mark[static_cast<std::size_t>(i)]) {
        mark[static_cast<std::size_t>(i)] = 1;
        stack.push_back(i);
      }
    }
  }
  return mark;
}

// The solves with A = (I - Q) and its transpose. BiCGSTAB first: the transient block of a
// walker's chain has one eigenvalue near 1 (lambda) and the rest well inside the unit disc (the
// gait's multipliers), so a Krylov method needs tens of products, where the LU of a mesh whose
// images spread over many cells fills in (a 10^4-cell reachable mesh of the arc-foot walker
// took 0.6 GB and 12 s). UMFPACK's LU takes over, for good, when BiCGSTAB does not reach its
// tolerance or a solution is too large to trust (its error is about the solution times the
// residual tolerance), as on gentle terrain, whose times reach 10^12.
class ChainSolver {
 public:
  ChainSolver(const detail::Triplets& a, MetastabilityChainOptions::Solver choice) : a_(a) {
    using S = MetastabilityChainOptions::Solver;
    if (choice == S::lu || (choice == S::automatic && a.n <= kLuCells)) {
      use_lu();
      return;
    }
    std::vector<Eigen::Triplet<double, long>> t;
    t.reserve(a.val.size());
    for (std::size_t k = 0; k < a.val.size(); ++k) t.emplace_back(a.row[k], a.col[k], a.val[k]);
    A_.resize(a.n, a.n);
    A_.setFromTriplets(t.begin(), t.end());
    At_ = A_.transpose();
  }
  std::vector<double> solve(const std::vector<double>& b) { return solve(b, false); }
  std::vector<double> solve_transpose(const std::vector<double>& b) { return solve(b, true); }
  const char* name() const { return lu_ ? "lu" : "bicgstab"; }
  long factor_nonzeros() const { return lu_ ? lu_->factor_nonzeros() : 0; }
  long iterations() const { return iterations_; }

 private:
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor, long>;
  static constexpr long kLuCells = 2000;         // small chains: the LU is cheap and exact
  static constexpr double kTrustedSize = 1e7;    // relative error about 1e-6 at the tolerance below
  static constexpr double kTolerance = 1e-13;
  static constexpr int kMaxIterations = 1000;

  void use_lu() {
    lu_ = std::make_unique<detail::SparseLu>(a_);
    A_ = Matrix(), At_ = Matrix();
  }
  std::vector<double> solve(const std::vector<double>& b, bool transpose) {
    if (!lu_) {
      Eigen::BiCGSTAB<Matrix> k;
      k.setTolerance(kTolerance);
      k.setMaxIterations(kMaxIterations);
      k.compute(transpose ? At_ : A_);
      const Eigen::Map<const Eigen::VectorXd> rhs(b.data(), static_cast<Eigen::Index>(b.size()));
      const Eigen::VectorXd x = k.solve(rhs);
      iterations_ += k.iterations();
      const double scale = rhs.cwiseAbs().maxCoeff();
      if (k.info() == Eigen::Success && x.allFinite() && x.cwiseAbs().maxCoeff() <= kTrustedSize * scale)
        return std::vector<double>(x.data(), x.data() + x.size());
      use_lu();
    }
    return transpose ? lu_->solve_transpose(b) : lu_->solve(b);
  }

  const detail::Triplets& a_;
  Matrix A_, At_;
  std::unique_ptr<detail::SparseLu> lu_;
  long iterations_ = 0;
};

void solve_chain(const MetastabilityChainOptions& opt, MetastabilityChain& m) {
  const long n = m.cell_count();
  // A fall is certain from a cell iff it cannot reach a cell from which no fall is reachable.
  std::vector<char> falls(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) falls[static_cast<std::size_t>(i)] = m.fall[static_cast<std::size_t>(i)] > 0.0;
  falls = reaching(m, std::move(falls));
  std::vector<char> trapped(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) trapped[static_cast<std::size_t>(i)] = !falls[static_cast<std::size_t>(i)];
  const std::vector<char> infinite = reaching(m, std::move(trapped));

  // The cells where the fall is certain, renumbered 0..nf-1: they only reach each other, so
  // (I - Q) restricted to them is nonsingular.
  std::vector<long> id(static_cast<std::size_t>(n), -1), cell_of;
  for (long i = 0; i < n; ++i)
    if (!infinite[static_cast<std::size_t>(i)]) {
      id[static_cast<std::size_t>(i)] = static_cast<long>(cell_of.size());
      cell_of.push_back(i);
    }
  const long nf = static_cast<long>(cell_of.size());
  m.never_fall_cells = n - nf;
  detail::Triplets a;
  a.n = nf;
  for (long r = 0; r < nf; ++r) {
    const long i = cell_of[static_cast<std::size_t>(r)];
    // The diagonal 1 - Q_ii as fall_i + sum_{j != i} Q_ij (Grassmann-Taksar-Heyman's way): the
    // row sums of (I - Q) are then the fall probabilities exactly, however small, where 1 - Q_ii
    // would round them away (a fall rate of 1e-17 made t negative on gentle terrain).
    double diagonal = m.fall[static_cast<std::size_t>(i)];
    for (long k = m.ptr[static_cast<std::size_t>(i)]; k < m.ptr[static_cast<std::size_t>(i) + 1]; ++k) {
      const long j = m.to[static_cast<std::size_t>(k)];
      if (j == i) continue;
      diagonal += m.prob[static_cast<std::size_t>(k)];
      a.row.push_back(r);
      a.col.push_back(id[static_cast<std::size_t>(j)]);
      a.val.push_back(-m.prob[static_cast<std::size_t>(k)]);
    }
    a.row.push_back(r);
    a.col.push_back(r);
    a.val.push_back(diagonal);
  }
  const auto stop = [&opt, &m] { return m.stopped = opt.stop && opt.stop->load(); };
  if (stop()) return;
  ChainSolver lu(a, opt.solver);
  const std::vector<double> t = lu.solve(std::vector<double>(static_cast<std::size_t>(nf), 1.0));
  struct Report {  // what solved it, whichever way the function ends
    const ChainSolver& s;
    MetastabilityChain& m;
    ~Report() { m.solver = s.name(), m.factor_nonzeros = s.factor_nonzeros(), m.solver_iterations = s.iterations(); }
  } report{lu, m};
  m.steps_to_fall.assign(static_cast<std::size_t>(n), kInf);
  m.times_resolved = true;
  for (long r = 0; r < nf; ++r) {
    const double v = t[static_cast<std::size_t>(r)];
    m.steps_to_fall[static_cast<std::size_t>(cell_of[static_cast<std::size_t>(r)])] = v;
    // The solve's relative error grows like t eps (the condition of (I - Q) is about max t).
    if (!(v >= 1.0 - 1e-9) || !(v <= kMaxResolvedSteps)) m.times_resolved = false;
  }

  m.qsd.clear();
  if (m.never_fall_cells > 0 || nf == 0) {
    m.lambda = 1.0;
    m.mfpt_qsd = m.mfpt_lambda = kInf;
    m.eigen = {true, 0, 0.0, "some cells never fall"};
    if (nf == 0) m.eigen.note = "no cell can fall";
    return;
  }
  // Power iteration with (I - Q)^{-T}: its dominant eigenvalue is 1 / (1 - lambda), and since
  // (I - Q)^{-1} = sum Q^k >= 0, a positive start stays positive (the QSD is a distribution).
  std::vector<double> q(static_cast<std::size_t>(n), 1.0 / static_cast<double>(n)), r(static_cast<std::size_t>(n));
  m.eigen = {};
  for (int it = 1; it <= opt.max_iterations; ++it) {
    if (stop()) return;
    std::vector<double> y = lu.solve_transpose(q);
    double sum = 0.0;
    for (double v : y) sum += v;
    if (!(sum > 0.0) || !std::isfinite(sum)) {
      m.eigen.note = "the inverse iteration lost positivity (sum " + text(sum) + ")";
      break;
    }
    for (double& v : y) v /= sum;
    q.swap(y);
    // 1 - lambda as the QSD's fall flux, q^T fall (q^T Q 1 = lambda q^T 1), which keeps a fall
    // rate of 1e-17 where 1 - 1/sum would round it to 0: near-singular (I - Q) spoils the scale
    // of the solve, not the direction inverse iteration is after.
    double flux = 0.0;
    for (long i = 0; i < n; ++i) flux += q[static_cast<std::size_t>(i)] * m.fall[static_cast<std::size_t>(i)];
    m.lambda = 1.0 - flux;
    // Residual ||Q^T q - lambda q||_1, with Q's rows as stored.
    for (long j = 0; j < n; ++j) r[static_cast<std::size_t>(j)] = -m.lambda * q[static_cast<std::size_t>(j)];
    for (long i = 0; i < n; ++i)
      for (long k = m.ptr[static_cast<std::size_t>(i)]; k < m.ptr[static_cast<std::size_t>(i) + 1]; ++k)
        r[static_cast<std::size_t>(m.to[static_cast<std::size_t>(k)])] += q[static_cast<std::size_t>(i)] * m.prob[static_cast<std::size_t>(k)];
    double res = 0.0;
    for (double v : r) res += std::abs(v);
    m.eigen.iterations = it;
    m.eigen.residual = res;
    // Or at the rounding floor of the residual's sums: then 1 - lambda is good to about 1e-14
    // absolutely (the note below says when that is not relative accuracy).
    if (res <= opt.eigen_tol * flux || res <= kResidualFloor) {
      m.eigen.converged = true;
      break;
    }
  }
  m.qsd = std::move(q);
  m.mfpt_lambda = 1.0 / (1.0 - m.lambda);
  if (m.eigen.note.empty() && 1.0 - m.lambda < 1e-12)
    m.eigen.note = "1 - lambda is below 1e-12: only its order of magnitude is resolved";
  double s = 0.0;
  for (long i = 0; i < n; ++i) s += m.qsd[static_cast<std::size_t>(i)] * m.steps_to_fall[static_cast<std::size_t>(i)];
  m.mfpt_qsd = s;
}

}  // namespace

namespace {

// Every cell of the box, in parallel over blocks of cells.
void build_box(const MetastabilityChainOptions& opt, const ChainStepperFactory& stepper, MetastabilityChain& m) {
  const long n = m.mesh.cell_count();
  const long items = (n + kCellsPerItem - 1) / kCellsPerItem;
  std::vector<Block> blocks(static_cast<std::size_t>(items));
  ParallelOptions par;
  par.threads = opt.threads;
  par.stop = opt.stop;  // the blocks after a stop are not stepped
  WorkerLocal<ChainStepper> local(par, items, [&stepper] { return stepper(); });
  const auto identity = [](long c) { return c; };
  const long ran = parallel_for(items, par, [&](long item, int worker) {
    const long first = item * kCellsPerItem;
    blocks[static_cast<std::size_t>(item)] = step_block(opt, first, std::min(n, first + kCellsPerItem), identity, local.get(worker));
  });
  if ((m.stopped = ran < items)) return;
  m.ptr.assign(1, 0);
  m.ptr.reserve(static_cast<std::size_t>(n) + 1);
  m.fall.reserve(static_cast<std::size_t>(n));
  for (Block& b : blocks) {
    for (long c : b.count) m.ptr.push_back(m.ptr.back() + c);
    m.to.insert(m.to.end(), b.to.begin(), b.to.end());
    m.prob.insert(m.prob.end(), b.prob.begin(), b.prob.end());
    m.fall.insert(m.fall.end(), b.fall.begin(), b.fall.end());
    b = Block{};
  }
}

// A block of a reachable round on another process: the mesh and the cells, out; the block's
// transitions, back ("MCBK", "MCRS": util/binary_codec.hpp sections, checked on reading).
std::string block_task(const MeshBox& mesh, const std::vector<long>& cells, long first, long last) {
  SectionWriter w("MCBK");
  w.pod(static_cast<std::int32_t>(mesh.dim()));
  for (int k = 0; k < mesh.dim(); ++k) {
    w.pod(mesh.lo[k]);
    w.pod(mesh.hi[k]);
    w.pod(static_cast<std::int64_t>(mesh.cells[static_cast<std::size_t>(k)]));
  }
  w.pod(static_cast<std::uint64_t>(last - first));
  for (long i = first; i < last; ++i) w.pod(static_cast<std::int64_t>(cells[static_cast<std::size_t>(i)]));
  return section_bytes(w);
}

std::string block_result(const Block& b) {
  SectionWriter w("MCRS");
  w.pod(static_cast<std::uint64_t>(b.count.size()));
  for (std::size_t c = 0; c < b.count.size(); ++c) {
    w.pod(static_cast<std::int64_t>(b.count[c]));
    w.pod(b.fall[c]);
  }
  w.pod(static_cast<std::uint64_t>(b.to.size()));
  for (std::size_t k = 0; k < b.to.size(); ++k) {
    w.pod(static_cast<std::int64_t>(b.to[k]));
    w.pod(b.prob[k]);
  }
  return section_bytes(w);
}

Block read_block_result(const std::string& bytes, long cells) {
  SectionReader r = read_section_bytes(bytes, "MCRS");
  Block b;
  if (r.count(16) != static_cast<std::uint64_t>(cells)) r.corrupt("not the block's number of cells");
  long total = 0;
  for (long c = 0; c < cells; ++c) {
    b.count.push_back(static_cast<long>(r.pod<std::int64_t>()));
    b.fall.push_back(r.pod<double>());
    if (b.count.back() < 0) r.corrupt("a negative transition count");
    total += b.count.back();
  }
  if (r.count(16) != static_cast<std::uint64_t>(total)) r.corrupt("not the cells' number of transitions");
  for (long k = 0; k < total; ++k) {
    b.to.push_back(static_cast<long>(r.pod<std::int64_t>()));
    b.prob.push_back(r.pod<double>());
  }
  r.finish();
  return b;
}

constexpr const char* kRound = "round";
constexpr const char* kChainsDone = "chains done";

void announce(const MetastabilityChainOptions& opt, const char* what) {
  if (!opt.distributor || !opt.channel) return;
  for (int p = 1; p < opt.channel->processes(); ++p) opt.channel->send(p, what);
}

// One cell's transitions, found by the search.
struct Row {
  long cell;
  std::vector<long> to;  // mesh cell numbers, increasing
  std::vector<double> prob;
  double fall;
};

// The cells reachable from reach_from's, breadth first: each round steps the cells the last one
// found (sorted, in parallel blocks) and adds the targets not seen yet in (cell, target) order,
// so the set, and which cells a cap leaves out, do not depend on the threads.
// Stopped (opt.stop) between rounds, where no other process is stepping: stopped, and no rows.
std::vector<Row> search_reachable(const MetastabilityChainOptions& opt, const ChainStepperFactory& stepper, bool& truncated,
                                  bool& stopped) {
  const double per_cell = bytes_per_cell(opt);
  const long cap = std::max(1L, std::min(opt.max_cells, static_cast<long>(std::min(9e18, opt.max_memory / per_cell))));
  std::unordered_set<long> seen{*opt.mesh.locate(*opt.reach_from)};
  std::vector<long> frontier(seen.begin(), seen.end());
  std::vector<Row> rows;
  ParallelOptions par;
  par.threads = opt.threads;
  std::vector<std::unique_ptr<ChainStepper>> steppers(static_cast<std::size_t>(std::max(1, resolve_threads(par.threads))));
  truncated = stopped = false;
  while (!frontier.empty()) {
    if (opt.stop && opt.stop->load()) {
      stopped = true;
      return {};
    }
    const long n = static_cast<long>(frontier.size());
    const long items = (n + kCellsPerItem - 1) / kCellsPerItem;
    std::vector<Block> blocks(static_cast<std::size_t>(items));
    const auto cell_of = [&frontier](long i) { return frontier[static_cast<std::size_t>(i)]; };
    const auto body = [&](long item, int worker) {
      auto& st = steppers[static_cast<std::size_t>(worker)];
      if (!st) st = stepper();
      const long first = item * kCellsPerItem;
      blocks[static_cast<std::size_t>(item)] = step_block(opt, first, std::min(n, first + kCellsPerItem), cell_of, *st);
    };
    if (opt.distributor && opt.channel) {
      RemoteItems remote;
      remote.task = [&](long item) {
        return block_task(opt.mesh, frontier, item * kCellsPerItem, std::min(n, (item + 1) * kCellsPerItem));
      };
      remote.accept = [&](long item, const std::string& result) {
        const long first = item * kCellsPerItem;
        blocks[static_cast<std::size_t>(item)] = read_block_result(result, std::min(n, first + kCellsPerItem) - first);
      };
      announce(opt, kRound);
      distributed_for(items, par, opt.distributor, body, remote);
    } else {
      parallel_for(items, par, body);
    }
    std::vector<long> next;
    long i = 0;
    for (Block& b : blocks) {
      std::size_t k = 0;
      for (std::size_t c = 0; c < b.count.size(); ++c, ++i) {
        Row r{frontier[static_cast<std::size_t>(i)], {}, {}, b.fall[c]};
        for (long e = 0; e < b.count[c]; ++e, ++k) {
          const long t = b.to[k];
          if (!seen.count(t)) {
            if (static_cast<long>(seen.size()) >= cap) {
              truncated = true;
              r.fall += b.prob[k];  // a cell left out: its transitions count as falls
              continue;
            }
            seen.insert(t);
            next.push_back(t);
          }
          r.to.push_back(t);
          r.prob.push_back(b.prob[k]);
        }
        rows.push_back(std::move(r));
      }
      b = Block{};
    }
    std::sort(next.begin(), next.end());
    frontier.swap(next);
  }
  return rows;
}

// The reachable cells as the chain's states, numbered in increasing cell order.
void build_reachable(const MetastabilityChainOptions& opt, const ChainStepperFactory& stepper, MetastabilityChain& m) {
  std::vector<Row> rows = search_reachable(opt, stepper, m.truncated, m.stopped);
  if (m.stopped) return;
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.cell < b.cell; });
  m.lattice.reserve(rows.size());
  for (const Row& r : rows) m.lattice.push_back(r.cell);
  m.ptr.assign(1, 0);
  m.ptr.reserve(rows.size() + 1);
  m.fall.reserve(rows.size());
  for (Row& r : rows) {
    // Every target was seen, so it is a state; the numbering keeps the targets increasing.
    for (long t : r.to) m.to.push_back(std::lower_bound(m.lattice.begin(), m.lattice.end(), t) - m.lattice.begin());
    m.prob.insert(m.prob.end(), r.prob.begin(), r.prob.end());
    m.fall.push_back(r.fall);
    m.ptr.push_back(static_cast<long>(m.to.size()));
    r = Row{};
  }
}

}  // namespace

MetastabilityChain build_metastability_chain(const MetastabilityChainOptions& opt, const ChainStepperFactory& stepper) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  MetastabilityChain m;
  m.mesh = opt.mesh;
  m.nodes = static_cast<long>(opt.slopes.size());
  m.samples = opt.samples;
  if (opt.reach_from) build_reachable(opt, stepper, m);
  else build_box(opt, stepper, m);
  m.build_seconds = seconds_since(t0);
  if (m.stopped) return m;
  const auto t1 = std::chrono::steady_clock::now();
  solve_chain(opt, m);
  m.solve_seconds = seconds_since(t1);
  return m;
}

void serve_metastability_chains(const MetastabilityChainOptions& opt, const ChainStepperFactory& stepper) {
  if (!opt.distributor || !opt.channel) return;
  ParallelOptions par;
  par.threads = opt.threads;
  std::vector<std::unique_ptr<ChainStepper>> steppers(static_cast<std::size_t>(std::max(1, resolve_threads(par.threads))));
  RemoteItems remote;
  remote.run = [&](const std::string& task, int worker) {
    SectionReader r = read_section_bytes(task, "MCBK");
    MetastabilityChainOptions o = opt;
    const auto d = r.pod<std::int32_t>();
    if (d < 1 || d > 3) r.corrupt("a mesh of " + std::to_string(d) + " coordinates");
    o.mesh.lo.resize(d), o.mesh.hi.resize(d), o.mesh.cells.assign(static_cast<std::size_t>(d), 1);
    for (int k = 0; k < d; ++k) {
      o.mesh.lo[k] = r.pod<double>();
      o.mesh.hi[k] = r.pod<double>();
      o.mesh.cells[static_cast<std::size_t>(k)] = static_cast<long>(r.pod<std::int64_t>());
    }
    std::vector<long> cells(static_cast<std::size_t>(r.count(8)));
    for (long& c : cells) c = static_cast<long>(r.pod<std::int64_t>());
    r.finish();
    o.mesh.validate(kMaxLatticeCells);
    auto& st = steppers[static_cast<std::size_t>(worker)];
    if (!st) st = stepper();
    const auto cell_of = [&cells](long i) { return cells[static_cast<std::size_t>(i)]; };
    return block_result(step_block(o, 0, static_cast<long>(cells.size()), cell_of, *st));
  };
  for (;;) {
    const std::string m = opt.channel->receive(0);
    if (m == kChainsDone) return;
    if (m != kRound) throw std::invalid_argument("metastability chain: an unexpected message from process 0");
    distributed_for(0, par, opt.distributor, [](long, int) {}, remote);
  }
}

void end_remote_chains(const MetastabilityChainOptions& opt) { announce(opt, kChainsDone); }

// ---- refinement ---------------------------------------------------------------------------------

void ChainRefinementOptions::validate() const {
  chain.validate();
  require_option(start.size() == chain.mesh.dim() && start.allFinite() && chain.mesh.locate(start).has_value(), "start",
                 "", "must be a finite section state inside {chain.mesh.lo} .. {chain.mesh.hi}");
  require_option(tolerance > 0.0 && tolerance < 1.0, "tolerance", text(tolerance), "must be in (0, 1)");
  require_option(max_levels >= 2 && max_levels <= 30, "max_levels", std::to_string(max_levels), "must be in [2, 30]");
  for (const auto& c : cells) {
    MeshBox m = chain.mesh;
    m.cells = c;
    try {
      m.validate(chain.reach_from ? kMaxLatticeCells : 1e9);
    } catch (const OptionError& e) {
      throw OptionError("cells", e.value(), "each level " + e.reason());
    }
  }
}

namespace {

// The ratio by which every coordinate's spacing shrinks from `coarse` to `fine` cells (NaN unless
// it is one ratio above 1 for all).
double refinement_ratio(const std::vector<long>& coarse, const std::vector<long>& fine) {
  if (coarse.size() != fine.size() || coarse.empty()) return NAN;
  const double r = static_cast<double>(fine[0]) / static_cast<double>(coarse[0]);
  for (std::size_t i = 1; i < coarse.size(); ++i)
    if (std::abs(static_cast<double>(fine[i]) / static_cast<double>(coarse[i]) - r) > 1e-12 * r) return NAN;
  return r > 1.0 ? r : NAN;
}

// Level l's extrapolations with the level before it (and its change and observed order with the
// two before). A truncated level's MFPT is a lower bound, which no extrapolation corrects.
void extrapolate_level(const std::vector<ChainLevel>& before, ChainLevel& l) {
  if (before.empty() || l.truncated) return;
  const ChainLevel& p = before.back();
  const double r = refinement_ratio(p.cells, l.cells);
  if (std::isnan(r)) return;
  const MfptExtrapolation e = extrapolate_mfpt(p.mfpt_start, l.mfpt_start, r);
  l.mfpt_extrapolated = e.mfpt;
  l.mfpt_lambda_extrapolated = extrapolate_mfpt(p.mfpt_lambda, l.mfpt_lambda, r).mfpt;
  if (std::isfinite(p.mfpt_extrapolated) && std::isfinite(l.mfpt_extrapolated)) {
    // The band: the correction's (x 1.25), or the extrapolation's own change if larger.
    l.extrapolated_change = std::abs(l.mfpt_extrapolated - p.mfpt_extrapolated) / p.mfpt_extrapolated;
    l.extrapolation_error = std::max(e.log_error, std::log1p(l.extrapolated_change));
  } else {
    // Two levels only, so nothing confirms the order: three times the correction (Roache).
    l.extrapolation_error = extrapolate_mfpt(p.mfpt_start, l.mfpt_start, r, 2.0, 3.0).log_error;
  }
  if (before.size() >= 2 && refinement_ratio(before[before.size() - 2].cells, p.cells) == r)
    l.observed_order = observed_mesh_order(before[before.size() - 2].mfpt_start, p.mfpt_start, l.mfpt_start, r);
}

}  // namespace

ChainRefinement refine_metastability_chain(const ChainRefinementOptions& opt, const ChainStepperFactory& stepper) {
  opt.validate();
  ChainRefinement out;
  const int levels = opt.cells.empty() ? opt.max_levels : static_cast<int>(opt.cells.size());
  MetastabilityChainOptions co = opt.chain;
  for (int level = 0; level < levels; ++level) {
    if (opt.chain.stop && opt.chain.stop->load()) {
      out.status = "stopped";
      return out;
    }
    if (level > 0) {
      if (opt.cells.empty()) co.mesh = co.mesh.refined(2);
      else co.mesh.cells = opt.cells[static_cast<std::size_t>(level)];
      if (!co.reach_from && co.memory_estimate() > co.max_memory) {
        out.status = "max_memory";
        return out;
      }
      double lattice = 1.0;
      for (long c : co.mesh.cells) lattice *= static_cast<double>(c);
      if (co.reach_from && lattice > kMaxLatticeCells) {
        out.status = "max_cells";
        return out;
      }
    } else if (!opt.cells.empty()) {
      co.mesh.cells = opt.cells[0];
    }
    const auto t0 = std::chrono::steady_clock::now();
    out.finest = build_metastability_chain(co, stepper);
    if (out.finest.stopped) {
      out.status = "stopped";
      return out;
    }
    ChainLevel l;
    l.cells = co.mesh.cells;
    l.cell_count = out.finest.cell_count();
    l.mfpt_start = out.finest.mfpt_from(opt.start).value_or(NAN);
    l.lambda = out.finest.lambda;
    l.mfpt_lambda = out.finest.mfpt_lambda;
    l.eigen_converged = out.finest.eigen.converged;
    l.truncated = out.finest.truncated;
    l.seconds = seconds_since(t0);
    const double prev = out.levels.empty() ? NAN : out.levels.back().mfpt_start;
    if (!out.levels.empty()) l.relative_change = std::abs(l.mfpt_start - prev) / prev;
    if (opt.extrapolate) extrapolate_level(out.levels, l);
    out.levels.push_back(l);
    // A truncated level's MFPT is a lower bound, so it ends the refinement whatever it changed.
    if (l.truncated) {
      out.status = "max_cells";
      return out;
    }
    if (out.levels.size() < 2) continue;
    if (std::isinf(prev) && std::isinf(l.mfpt_start)) {
      out.status = "infinite";
      return out;
    }
    if (l.relative_change < opt.tolerance || l.extrapolated_change < opt.tolerance) {
      out.status = "converged";
      return out;
    }
  }
  out.status = opt.cells.empty() ? "max_levels" : "cells";
  return out;
}

}  // namespace saunter::analysis
