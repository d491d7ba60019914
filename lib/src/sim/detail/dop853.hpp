// Fixed-size, allocation-free Dormand-Prince 8(5,3) integrator ("DOP853") with
// its 7th-order dense output.
//
// Method and control logic follow E. Hairer, S.P. Norsett, G. Wanner, "Solving
// Ordinary Differential Equations I. Nonstiff Problems", 2nd ed., Springer 1993,
// section II.10, and the authors' reference code dop853.f (version of April 25,
// 1996, small corrections March 4, 2002; http://www.unige.ch/~hairer/prog/nonstiff/
// dop853.f). All coefficients below were transcribed from dop853.f and
// cross-checked against SciPy's scipy/integrate/_ivp/dop853_coefficients.py.
// tests/sim/dop853_test.cpp verifies them through the order conditions.
//
// Intended for tiny systems (a handful to ~30 states) where per-step overhead of a
// general-purpose solver dominates: N is a compile-time size, all storage lives in
// the object, and the stage linear combinations are generated at compile time from
// the (sparse) tableau so the stepper cannot disagree with the tested coefficients.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace saunter::sim::detail {

struct Dop853Options {
  double rtol = 1e-10;   // relative tolerance; error weight sk = atol + rtol*max(|y0|,|y1|)
  double atol = 1e-12;   // absolute tolerance (0 allowed: pure relative control)
  double h_init = 0.0;   // 0 = automatic initial step (Hairer's HINIT)
  double h_max = 0.0;    // 0 = unlimited
  // Max step attempts (accepted + rejected) since init(), like dop853.f's NMAX for
  // one integration; raise it for long runs that never re-init.
  long max_steps = 100000;
  // Step-size controller, defaults as in dop853.f.
  double safety = 0.9;   // WORK(2)
  double facl = 0.333;   // lower bound of h_new/h_old (WORK(3))
  double facr = 6.0;     // upper bound of h_new/h_old (WORK(4))
  double beta = 0.0;     // Lund stabilisation exponent (WORK(5)); 0 = plain control
  // Fixed-step mode: every step has length h_init, except one adjusted to land on
  // t_limit (shorter, or up to 1% longer as in dop853.f); no error estimate, no
  // rejections. For convergence studies and callers that want a fixed grid.
  bool fixed_step = false;

  void validate() const {
    auto bad = [](const char* field, const char* range, double v) {
      char got[32];
      std::snprintf(got, sizeof got, "%g", v);  // to_string would print 1e-12 as 0.000000
      throw std::invalid_argument(std::string("Dop853Options::") + field + " must be " + range + " (got " +
                                  got + ")");
    };
    if (!(std::isfinite(rtol) && rtol > 0.0)) bad("rtol", "finite and > 0", rtol);
    if (!(std::isfinite(atol) && atol >= 0.0)) bad("atol", "finite and >= 0", atol);
    if (!(std::isfinite(h_init) && h_init >= 0.0)) bad("h_init", "finite and >= 0 (0 = automatic)", h_init);
    if (!(std::isfinite(h_max) && h_max >= 0.0)) bad("h_max", "finite and >= 0 (0 = unlimited)", h_max);
    if (max_steps <= 0) bad("max_steps", "> 0", static_cast<double>(max_steps));
    if (!(safety > 1e-4 && safety < 1.0)) bad("safety", "in (1e-4, 1)", safety);
    if (!(facl > 0.0 && facl <= 1.0)) bad("facl", "in (0, 1]", facl);
    if (!(std::isfinite(facr) && facr >= 1.0)) bad("facr", "finite and >= 1", facr);
    if (!(beta >= 0.0 && beta <= 0.2)) bad("beta", "in [0, 0.2]", beta);
    if (fixed_step && !(h_init > 0.0)) bad("h_init", "> 0 when fixed_step is set", h_init);
  }
};

enum class Dop853Status { ok, step_too_small, too_many_steps, non_finite };

/// The step-size controller's error exponents (dop853.f's), shared by Dop853 and the ensemble so
/// that both take the same steps.
struct Dop853Control {
  double expo1 = 0.125, beta = 0.0;
  explicit Dop853Control(double b = 0.0) : expo1(1.0 / 8.0 - 0.2 * b), beta(b) {}
  /// log of dop853.f's initial FACOLD (1e-4).
  static double log_facold0() { return std::log(1e-4); }
  /// err^expo1 (the factor of a rejected step); three square roots when beta = 0.
  double err_pow(double err) const {
    return beta == 0.0 ? std::sqrt(std::sqrt(std::sqrt(err))) : std::pow(err, expo1);
  }
  /// The factor of an accepted step, err^expo1 / facold^beta, with facold the last accepted
  /// step's max(err, 1e-4), carried as its log (one log and one exp instead of two pows).
  double accepted(double err, double& log_facold) const {
    if (beta == 0.0) return err_pow(err);
    const double le = std::log(err);
    const double fac = accepted_from_log(le, log_facold);
    log_facold = next_log_facold(err, le);
    return fac;
  }
  /// accepted() from log(err) (T: double, or the ensemble's SIMD pack of lanes), beta > 0.
  template <class T>
  T accepted_from_log(const T& log_err, const T& log_facold) const {
    using std::exp;
    return exp(T(expo1) * log_err - T(beta) * log_facold);
  }
  /// log of the next FACOLD, max(err, 1e-4).
  static double next_log_facold(double err, double log_err) { return err > 1e-4 ? log_err : log_facold0(); }
};

// Butcher tableau of DOP853, 0-based: index i here is Hairer's stage i+1.
// Stages 0..11 form a step; stage 12 (c=1, row = b) is f at the new point, i.e. the
// FSAL stage that becomes stage 0 of the next step; stages 13..15 are the three
// extra evaluations needed only by the dense output.
namespace dop853_tableau {

inline constexpr int kStages = 16;
using Row = std::array<double, kStages>;

inline constexpr Row c = {
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510e+00,
    0.281649658092772603273242802490e+00,
    0.333333333333333333333333333333e+00,
    0.25,
    0.307692307692307692307692307692e+00,
    0.651282051282051282051282051282e+00,
    0.6,
    0.857142857142857142857142857142e+00,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778e+00,
};

// a[i][j] = Hairer's a_{i+1,j+1}; row 12 is b (weights of the 8th-order solution).
inline constexpr std::array<Row, kStages> a = [] {
  std::array<Row, kStages> m{};
  m[1][0] = 5.26001519587677318785587544488e-2;
  m[2][0] = 1.97250569845378994544595329183e-2;
  m[2][1] = 5.91751709536136983633785987549e-2;
  m[3][0] = 2.95875854768068491816892993775e-2;
  m[3][2] = 8.87627564304205475450678981324e-2;
  m[4][0] = 2.41365134159266685502369798665e-1;
  m[4][2] = -8.84549479328286085344864962717e-1;
  m[4][3] = 9.24834003261792003115737966543e-1;
  m[5][0] = 3.7037037037037037037037037037e-2;
  m[5][3] = 1.70828608729473871279604482173e-1;
  m[5][4] = 1.25467687566822425016691814123e-1;
  m[6][0] = 3.7109375e-2;
  m[6][3] = 1.70252211019544039314978060272e-1;
  m[6][4] = 6.02165389804559606850219397283e-2;
  m[6][5] = -1.7578125e-2;
  m[7][0] = 3.70920001185047927108779319836e-2;
  m[7][3] = 1.70383925712239993810214054705e-1;
  m[7][4] = 1.07262030446373284651809199168e-1;
  m[7][5] = -1.53194377486244017527936158236e-2;
  m[7][6] = 8.27378916381402288758473766002e-3;
  m[8][0] = 6.24110958716075717114429577812e-1;
  m[8][3] = -3.36089262944694129406857109825e0;
  m[8][4] = -8.68219346841726006818189891453e-1;
  m[8][5] = 2.75920996994467083049415600797e1;
  m[8][6] = 2.01540675504778934086186788979e1;
  m[8][7] = -4.34898841810699588477366255144e1;
  m[9][0] = 4.77662536438264365890433908527e-1;
  m[9][3] = -2.48811461997166764192642586468e0;
  m[9][4] = -5.90290826836842996371446475743e-1;
  m[9][5] = 2.12300514481811942347288949897e1;
  m[9][6] = 1.52792336328824235832596922938e1;
  m[9][7] = -3.32882109689848629194453265587e1;
  m[9][8] = -2.03312017085086261358222928593e-2;
  m[10][0] = -9.3714243008598732571704021658e-1;
  m[10][3] = 5.18637242884406370830023853209e0;
  m[10][4] = 1.09143734899672957818500254654e0;
  m[10][5] = -8.14978701074692612513997267357e0;
  m[10][6] = -1.85200656599969598641566180701e1;
  m[10][7] = 2.27394870993505042818970056734e1;
  m[10][8] = 2.49360555267965238987089396762e0;
  m[10][9] = -3.0467644718982195003823669022e0;
  m[11][0] = 2.27331014751653820792359768449e0;
  m[11][3] = -1.05344954667372501984066689879e1;
  m[11][4] = -2.00087205822486249909675718444e0;
  m[11][5] = -1.79589318631187989172765950534e1;
  m[11][6] = 2.79488845294199600508499808837e1;
  m[11][7] = -2.85899827713502369474065508674e0;
  m[11][8] = -8.87285693353062954433549289258e0;
  m[11][9] = 1.23605671757943030647266201528e1;
  m[11][10] = 6.43392746015763530355970484046e-1;
  // b
  m[12][0] = 5.42937341165687622380535766363e-2;
  m[12][5] = 4.45031289275240888144113950566e0;
  m[12][6] = 1.89151789931450038304281599044e0;
  m[12][7] = -5.8012039600105847814672114227e0;
  m[12][8] = 3.1116436695781989440891606237e-1;
  m[12][9] = -1.52160949662516078556178806805e-1;
  m[12][10] = 2.01365400804030348374776537501e-1;
  m[12][11] = 4.47106157277725905176885569043e-2;
  // dense-output stages (Hairer's a14*, a15*, a16*)
  m[13][0] = 5.61675022830479523392909219681e-2;
  m[13][6] = 2.53500210216624811088794765333e-1;
  m[13][7] = -2.46239037470802489917441475441e-1;
  m[13][8] = -1.24191423263816360469010140626e-1;
  m[13][9] = 1.5329179827876569731206322685e-1;
  m[13][10] = 8.20105229563468988491666602057e-3;
  m[13][11] = 7.56789766054569976138603589584e-3;
  m[13][12] = -8.298e-3;
  m[14][0] = 3.18346481635021405060768473261e-2;
  m[14][5] = 2.83009096723667755288322961402e-2;
  m[14][6] = 5.35419883074385676223797384372e-2;
  m[14][7] = -5.49237485713909884646569340306e-2;
  m[14][10] = -1.08347328697249322858509316994e-4;
  m[14][11] = 3.82571090835658412954920192323e-4;
  m[14][12] = -3.40465008687404560802977114492e-4;
  m[14][13] = 1.41312443674632500278074618366e-1;
  m[15][0] = -4.28896301583791923408573538692e-1;
  m[15][5] = -4.69762141536116384314449447206e0;
  m[15][6] = 7.68342119606259904184240953878e0;
  m[15][7] = 4.06898981839711007970213554331e0;
  m[15][8] = 3.56727187455281109270669543021e-1;
  m[15][12] = -1.39902416515901462129418009734e-3;
  m[15][13] = 2.9475147891527723389556272149e0;
  m[15][14] = -9.15095847217987001081870187138e0;
  return m;
}();

inline constexpr const Row& b = a[12];

// Weights of the embedded 3rd-order solution (Hairer's bhh1..3, on stages 1, 9, 12).
inline constexpr Row bhh = [] {
  Row r{};
  r[0] = 0.244094488188976377952755905512e+00;
  r[8] = 0.733846688281611857341361741547e+00;
  r[11] = 0.220588235294117647058823529412e-01;
  return r;
}();

// b minus the embedded 5th-order weights (Hairer's er1, er6..er12).
inline constexpr Row er = [] {
  Row r{};
  r[0] = 0.1312004499419488073250102996e-01;
  r[5] = -0.1225156446376204440720569753e+01;
  r[6] = -0.4957589496572501915214079952e+00;
  r[7] = 0.1664377182454986536961530415e+01;
  r[8] = -0.3503288487499736816886487290e+00;
  r[9] = 0.3341791187130174790297318841e+00;
  r[10] = 0.8192320648511571246570742613e-01;
  r[11] = -0.2235530786388629525884427845e-01;
  return r;
}();

// Dense-output coefficients d[m][j] = Hairer's d_{m+4, j+1}, over all 16 stages.
inline constexpr std::array<Row, 4> d = [] {
  std::array<Row, 4> m{};
  m[0][0] = -0.84289382761090128651353491142e+01;
  m[0][5] = 0.56671495351937776962531783590e+00;
  m[0][6] = -0.30689499459498916912797304727e+01;
  m[0][7] = 0.23846676565120698287728149680e+01;
  m[0][8] = 0.21170345824450282767155149946e+01;
  m[0][9] = -0.87139158377797299206789907490e+00;
  m[0][10] = 0.22404374302607882758541771650e+01;
  m[0][11] = 0.63157877876946881815570249290e+00;
  m[0][12] = -0.88990336451333310820698117400e-01;
  m[0][13] = 0.18148505520854727256656404962e+02;
  m[0][14] = -0.91946323924783554000451984436e+01;
  m[0][15] = -0.44360363875948939664310572000e+01;

  m[1][0] = 0.10427508642579134603413151009e+02;
  m[1][5] = 0.24228349177525818288430175319e+03;
  m[1][6] = 0.16520045171727028198505394887e+03;
  m[1][7] = -0.37454675472269020279518312152e+03;
  m[1][8] = -0.22113666853125306036270938578e+02;
  m[1][9] = 0.77334326684722638389603898808e+01;
  m[1][10] = -0.30674084731089398182061213626e+02;
  m[1][11] = -0.93321305264302278729567221706e+01;
  m[1][12] = 0.15697238121770843886131091075e+02;
  m[1][13] = -0.31139403219565177677282850411e+02;
  m[1][14] = -0.93529243588444783865713862664e+01;
  m[1][15] = 0.35816841486394083752465898540e+02;

  m[2][0] = 0.19985053242002433820987653617e+02;
  m[2][5] = -0.38703730874935176555105901742e+03;
  m[2][6] = -0.18917813819516756882830838328e+03;
  m[2][7] = 0.52780815920542364900561016686e+03;
  m[2][8] = -0.11573902539959630126141871134e+02;
  m[2][9] = 0.68812326946963000169666922661e+01;
  m[2][10] = -0.10006050966910838403183860980e+01;
  m[2][11] = 0.77771377980534432092869265740e+00;
  m[2][12] = -0.27782057523535084065932004339e+01;
  m[2][13] = -0.60196695231264120758267380846e+02;
  m[2][14] = 0.84320405506677161018159903784e+02;
  m[2][15] = 0.11992291136182789328035130030e+02;

  m[3][0] = -0.25693933462703749003312586129e+02;
  m[3][5] = -0.15418974869023643374053993627e+03;
  m[3][6] = -0.23152937917604549567536039109e+03;
  m[3][7] = 0.35763911791061412378285349910e+03;
  m[3][8] = 0.93405324183624310003907691704e+02;
  m[3][9] = -0.37458323136451633156875139351e+02;
  m[3][10] = 0.10409964950896230045147246184e+03;
  m[3][11] = 0.29840293426660503123344363579e+02;
  m[3][12] = -0.43533456590011143754432175058e+02;
  m[3][13] = 0.96324553959188282948394950600e+02;
  m[3][14] = -0.39177261675615439165231486172e+02;
  m[3][15] = -0.14972683625798562581422125276e+03;
  return m;
}();

// b - bhh: the 8th-minus-3rd-order difference, so err3 needs no extra pass.
inline constexpr Row b_minus_bhh = [] {
  Row r{};
  for (int i = 0; i < kStages; ++i) r[i] = b[i] - bhh[i];
  return r;
}();

// Weight rows addressable by one integer, so a single compile-time helper builds
// every linear combination of stage derivatives.
inline constexpr int kRowB = 12;
inline constexpr int kRowEr = 16;
inline constexpr int kRowBhh = 17;
inline constexpr int kRowD = 18;  // 18..21 = d[0..3]
inline constexpr int kRowE3 = 22;

template <int R>
constexpr const Row& weights() {
  static_assert(R >= 0 && R <= kRowE3);
  if constexpr (R < kStages) return a[R];
  else if constexpr (R == kRowEr) return er;
  else if constexpr (R == kRowBhh) return bhh;
  else if constexpr (R == kRowE3) return b_minus_bhh;
  else return d[R - kRowD];
}

template <int R>
inline constexpr int kNnz = [] {
  int n = 0;
  for (double w : weights<R>()) n += (w != 0.0);
  return n;
}();

template <int R>
inline constexpr std::array<int, kNnz<R>> kNzIdx = [] {
  std::array<int, kNnz<R>> idx{};
  int n = 0;
  for (int j = 0; j < kStages; ++j)
    if (weights<R>()[j] != 0.0) idx[n++] = j;
  return idx;
}();

template <int R, int J>
inline constexpr double kW = weights<R>()[J];  // forces compile-time constants

// sum_j w_Rj * k[j] over the nonzero weights only, as one Eigen expression (one
// fused loop when assigned). Leaves are lvalue vectors, so returning the expression
// by value is safe while k lives.
template <int R, class V, std::size_t... P>
auto combo_impl(const std::array<V, kStages>& k, std::index_sequence<P...>) {
  return ((kW<R, kNzIdx<R>[P]> * k[kNzIdx<R>[P]]) + ...);
}

template <int R, class V>
auto combo(const std::array<V, kStages>& k) {
  static_assert(kNnz<R> > 0);
  return combo_impl<R>(k, std::make_index_sequence<static_cast<std::size_t>(kNnz<R>)>{});
}

// y + h * sum_j w_Rj k[j], evaluated as ((y + (h w_0) k_0) + ...) + (h w_last) k_last:
// the newest stage (highest index) enters only in the final multiply-add, which
// shortens the latency chain between consecutive stages.
template <int R, class V, std::size_t... P>
auto axpy_combo_impl(const V& y, double h, const std::array<V, kStages>& k, std::index_sequence<P...>) {
  return (y + ... + ((h * kW<R, kNzIdx<R>[P]>) * k[kNzIdx<R>[P]]));
}

template <int R, class V>
auto axpy_combo(const V& y, double h, const std::array<V, kStages>& k) {
  static_assert(kNnz<R> > 0);
  return axpy_combo_impl<R>(y, h, k, std::make_index_sequence<static_cast<std::size_t>(kNnz<R>)>{});
}

}  // namespace dop853_tableau

// NormDim: the dimension the RMS error norm divides by, N unless the caller integrates a system
// whose other NormDim - N components are identically zero (a passive walker's actuator
// quadratures): those would add only zeros to the norm, so leaving them out keeps the step-size
// control (to the rounding of sums taken in another order) and saves their arithmetic.
template <int N, int NormDim = N>
class Dop853 {
  static_assert(N > 0, "Dop853 needs a positive compile-time state size");
  static_assert(NormDim >= N, "Dop853: the norm's dimension covers the state");

 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  // F: any callable void(double t, const Vec& y, Vec& dydt). Throws
  // std::invalid_argument if opt is invalid. Costs one evaluation of f.
  template <class F>
  void init(F&& f, double t0, const Vec& y0, const Dop853Options& opt) {
    opt.validate();
    opt_ = opt;
    h_max_ = opt.h_max > 0.0 ? opt.h_max : std::numeric_limits<double>::infinity();
    inv_facl_ = 1.0 / opt.facl;
    inv_facr_ = 1.0 / opt.facr;
    control_ = Dop853Control(opt.beta);
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
    f(t_, static_cast<const Vec&>(y_), f_);
    n_evals_ = 1;
    n_steps_ = n_rejected_ = n_attempts_ = 0;
    h_abs_ = std::min(opt.h_init, h_max_);  // 0 -> computed lazily, once the direction is known
    h_last_ = 0.0;
    log_facold_ = Dop853Control::log_facold0();
    finite_ = std::isfinite(t0) && y_.allFinite() && f_.allFinite();
    initialized_ = true;
    stages_valid_ = dense_ready_ = false;
  }

  // Continues from a new state without a full init(): for impact maps, or whenever f
  // changes discontinuously at t (e.g. a control input update), since the FSAL
  // derivative carried over from the last step would be stale. Re-evaluates f (one
  // evaluation) and keeps options, counters and the step-size proposal, so no
  // step-size ramp-up follows.
  template <class F>
  void restart(F&& f, double t, const Vec& y) {
    if (!initialized_) throw std::logic_error("Dop853::restart called before init");
    const Vec y_copy = y;  // y may alias y_ or y_prev_
    t_ = t_prev_ = t;
    y_ = y_prev_ = y_copy;
    f(t_, static_cast<const Vec&>(y_), f_);
    ++n_evals_;
    finite_ = std::isfinite(t) && y_.allFinite() && f_.allFinite();
    stages_valid_ = dense_ready_ = false;
  }

  // One accepted step towards t_limit (either direction; +-inf = no limit), retrying
  // rejected attempts internally. A step that would pass t_limit (or stop within 1%
  // of a step short of it, as dop853.f does) is shortened to end exactly on t_limit.
  // On any failure status t, y and dydt stay at the last accepted point (the step
  // proposal keeps reductions from rejected attempts). Throws std::logic_error
  // before init(), std::invalid_argument if t_limit is NaN or equals t().
  template <class F>
  Dop853Status step(F&& f, double t_limit) {
    namespace tb = dop853_tableau;
    if (!initialized_) throw std::logic_error("Dop853::step called before init");
    if (std::isnan(t_limit) || t_limit == t_)
      throw std::invalid_argument("Dop853::step: t_limit must differ from t() and not be NaN");
    stages_valid_ = dense_ready_ = false;  // stage storage is about to be overwritten
    if (!finite_) return Dop853Status::non_finite;

    const double dir = t_limit > t_ ? 1.0 : -1.0;
    if (h_abs_ == 0.0) h_abs_ = initial_step(f, dir);
    k_[0] = f_;  // FSAL: first stage is the derivative at the current point
    bool rejected = false;  // previous attempt in this call was rejected (dop853's REJECT)

    for (;;) {
      if (n_attempts_ >= opt_.max_steps) return Dop853Status::too_many_steps;
      if (0.1 * h_abs_ <= std::abs(t_) * kUround) return Dop853Status::step_too_small;
      double h = dir * h_abs_;
      bool land = false;
      if (dir * (t_ + 1.01 * h - t_limit) > 0.0) {
        h = t_limit - t_;
        land = true;
      }
      ++n_attempts_;
      stages(f, h, std::make_integer_sequence<int, 11>{});
      n_evals_ += 11;

      y_new_ = tb::axpy_combo<tb::kRowB>(y_, h, k_);
      // b has nonzero weight on stages 0 and 5..11, and every other stage feeds
      // those, so a non-finite derivative shows up here.
      if (!y_new_.allFinite()) return Dop853Status::non_finite;

      double err = 0.0;
      if (!opt_.fixed_step) {
        // Hairer's combined estimate err5^2 / sqrt(err5^2 + 0.01*err3^2) with the
        // 5th- and 3rd-order differences: it is O(h^8), like the error of the
        // 8th-order result it controls, and never exceeds err5.
        const Eigen::Array<double, N, 1> inv_sk =
            (opt_.atol + opt_.rtol * y_.cwiseAbs().cwiseMax(y_new_.cwiseAbs()).array())
                .max(DBL_MIN)  // atol = 0 with y == 0: avoid 0/0
                .inverse();
        const double err5 = ((tb::combo<tb::kRowEr>(k_)).array() * inv_sk).square().sum();
        const double err3 = ((tb::combo<tb::kRowE3>(k_)).array() * inv_sk).square().sum();
        double deno = err5 + 0.01 * err3;
        if (deno <= 0.0) deno = 1.0;
        err = std::abs(h) * err5 * std::sqrt(1.0 / (NormDim * deno));
        if (std::isnan(err)) err = std::numeric_limits<double>::infinity();  // inf/inf: huge error
      }

      if (err <= 1.0) {
        const double t_new = land ? t_limit : t_ + h;  // land bit-exactly on t_limit
        f(t_new, static_cast<const Vec&>(y_new_), k_[12]);  // FSAL stage
        ++n_evals_;
        if (!k_[12].allFinite()) return Dop853Status::non_finite;

        if (!opt_.fixed_step) {
          double fac = control_.accepted(err, log_facold_);
          fac = std::max(inv_facr_, std::min(inv_facl_, fac / opt_.safety));
          double h_new = std::min(std::abs(h) / fac, h_max_);
          if (rejected) h_new = std::min(h_new, std::abs(h));
          // A step shortened to land on t_limit says little about the natural step
          // when growth was capped; keep the unshortened proposal so tiny landing
          // steps (events, control ticks) do not throttle the following steps.
          if (land && !rejected && fac == inv_facr_) h_new = std::max(h_new, h_abs_);
          h_abs_ = h_new;
        }
        t_prev_ = t_;
        y_prev_ = y_;
        t_ = t_new;
        y_ = y_new_;
        f_ = k_[12];
        h_last_ = h;
        ++n_steps_;
        stages_valid_ = true;
        return Dop853Status::ok;
      }

      h_abs_ = std::abs(h) / std::min(inv_facl_, control_.err_pow(err) / opt_.safety);
      ++n_rejected_;
      rejected = true;
    }
  }

  double t() const { return t_; }
  const Vec& y() const { return y_; }
  const Vec& dydt() const { return f_; }
  double t_prev() const { return t_prev_; }
  const Vec& y_prev() const { return y_prev_; }
  double h_last() const { return h_last_; }   // signed length of the last accepted step
  double h_next() const { return h_abs_; }    // magnitude proposed for the next step
  const Dop853Options& options() const { return opt_; }

  // Builds the 7th-order continuous extension of the last accepted step (3 extra
  // evaluations of f; repeated calls for the same step are free). Throws
  // std::logic_error if there is no accepted step whose stages are still held
  // (before the first step, or after a failed step()).
  template <class F>
  void prepare_dense(F&& f) {
    namespace tb = dop853_tableau;
    if (!stages_valid_) throw std::logic_error("Dop853::prepare_dense: no accepted step available");
    if (dense_ready_) return;
    const double h = h_last_;
    dense_stage<13>(f, h);
    dense_stage<14>(f, h);
    dense_stage<15>(f, h);
    n_evals_ += 3;
    r_[0] = y_prev_;
    r_[1] = y_ - y_prev_;
    r_[2] = h * k_[0] - r_[1];
    r_[3] = r_[1] - h * k_[12] - r_[2];
    r_[4] = h * tb::combo<tb::kRowD + 0>(k_);
    r_[5] = h * tb::combo<tb::kRowD + 1>(k_);
    r_[6] = h * tb::combo<tb::kRowD + 2>(k_);
    r_[7] = h * tb::combo<tb::kRowD + 3>(k_);
    dense_ready_ = true;
  }

  // y(t) from the continuous extension (dop853.f's CONTD8), for t in
  // [t_prev(), t()]; outside that interval it extrapolates. Requires prepare_dense()
  // since the last step(), else throws std::logic_error.
  Vec dense(double t) const {
    if (!dense_ready_) throw std::logic_error("Dop853::dense: call prepare_dense after the step");
    const double s = (t - t_prev_) / h_last_;
    const double s1 = 1.0 - s;
    Vec out = r_[0] + s * (r_[1] + s1 * (r_[2] + s * (r_[3] + s1 * (r_[4] + s * (r_[5] + s1 * (r_[6] + s * r_[7]))))));
    return out;
  }

  long n_steps() const { return n_steps_; }        // accepted steps
  long n_rejected() const { return n_rejected_; }  // rejected attempts
  long n_evals() const { return n_evals_; }        // calls of f, including init/h_init/dense

 private:
  static constexpr double kUround = 2.3e-16;  // dop853.f's UROUND, for the step-too-small test

  template <class F, int... S>
  void stages(F& f, double h, std::integer_sequence<int, S...>) {
    (stage<S + 1>(f, h), ...);
  }

  template <int S, class F>
  void stage(F& f, double h) {
    y_stage_ = dop853_tableau::axpy_combo<S>(y_, h, k_);
    f(t_ + dop853_tableau::c[S] * h, static_cast<const Vec&>(y_stage_), k_[S]);
  }

  template <int S, class F>
  void dense_stage(F& f, double h) {
    y_stage_ = dop853_tableau::axpy_combo<S>(y_prev_, h, k_);
    f(t_prev_ + dop853_tableau::c[S] * h, static_cast<const Vec&>(y_stage_), k_[S]);
  }

  // Hairer's HINIT for order 8: h such that h^8 * max(|f0|, |f'|) ~ 0.01 in the
  // weighted norm, capped by 100x an explicit-Euler-based guess. One evaluation.
  template <class F>
  double initial_step(F& f, double dir) {
    const Eigen::Array<double, N, 1> inv_sk =
        (opt_.atol + opt_.rtol * y_.cwiseAbs().array()).max(DBL_MIN).inverse();
    const double dnf = (f_.array() * inv_sk).square().sum();
    const double dny = (y_.array() * inv_sk).square().sum();
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
    h = std::min(h, h_max_);
    y_stage_ = y_ + (dir * h) * f_;
    Vec f1;
    f(t_ + dir * h, static_cast<const Vec&>(y_stage_), f1);
    ++n_evals_;
    const double der2 = std::sqrt(((f1 - f_).array() * inv_sk).square().sum()) / h;
    const double der12 = std::max(der2, std::sqrt(dnf));
    const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 8.0);
    h = std::min({100.0 * h, h1, h_max_});
    // A non-finite probe leaves no usable estimate; start small and let control work.
    if (!(h > 0.0 && std::isfinite(h))) h = std::min(1e-6, h_max_);
    return h;
  }

  Dop853Options opt_{};
  double h_max_ = 0.0, inv_facl_ = 0.0, inv_facr_ = 0.0;
  Dop853Control control_{};
  double t_ = 0.0, t_prev_ = 0.0;
  double h_abs_ = 0.0;   // magnitude of the next step to try
  double h_last_ = 0.0;  // signed length of the last accepted step
  double log_facold_ = 0.0;  // log of dop853.f's FACOLD
  long n_steps_ = 0, n_rejected_ = 0, n_evals_ = 0, n_attempts_ = 0;
  bool initialized_ = false, finite_ = false, stages_valid_ = false, dense_ready_ = false;
  Vec y_ = Vec::Zero(), y_prev_ = Vec::Zero(), f_ = Vec::Zero();
  Vec y_new_ = Vec::Zero(), y_stage_ = Vec::Zero();
  std::array<Vec, dop853_tableau::kStages> k_{};  // k_[12] = f at the new point (FSAL)
  std::array<Vec, 8> r_{};                         // dense-output coefficients (CONT)
};

}  // namespace saunter::sim::detail
