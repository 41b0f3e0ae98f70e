#include "silo/tomas/outflow_ode.hpp"

#include <cmath>
#include <string>

#include "silo/core/validation.hpp"
#include "sundials_handles.hpp"

namespace silo::tomas {

namespace {

enum class Sensitivity { kT76, kBMin, kDragScale };

// Everything the CVODES callbacks need; lives on the stack of Solve().
struct UserData {
  RateEquation eq;
  DragCoefficients unit_drag;  // drag coefficients at drag_scale = 1
  double dA_dbmin = 0;         // -g/b [1/s^2]
  bool t76_prescribed = false;
  std::vector<Sensitivity> sensitivities;
  double target_velocity = 0;  // for root finding
  std::string last_message;    // last CVODE error message
};

double DRateDParameter(const UserData& d, Sensitivity which, double v) {
  const RateEquation& eq = d.eq;
  const double a = std::abs(v);
  switch (which) {
    case Sensitivity::kBMin:
      // Prescribed t76: Q = (w^2 - K^2)/A depends on A too (dQ/dA = -Q/A).
      return d.dA_dbmin * (d.t76_prescribed ? 1.0 + eq.Q * a * v / eq.A : 1.0);
    case Sensitivity::kT76: {
      const double w = std::sqrt(eq.K * eq.K + eq.Q * eq.A);  // = 1/t76
      return 2.0 * w * w * w * a * v / eq.A;                  // -dQ/dt76 * |v| v
    }
    case Sensitivity::kDragScale: {
      const double dQ_ds = d.t76_prescribed ? -2.0 * eq.K * d.unit_drag.K / eq.A : d.unit_drag.c2;
      return -2.0 * d.unit_drag.K * v - d.unit_drag.c15 * std::sqrt(a) * v - dQ_ds * a * v;
    }
  }
  return 0.0;
}

int Rhs(double /*t*/, N_Vector y, N_Vector ydot, void* user) {
  const auto& d = *static_cast<const UserData*>(user);
  const double v = NV_Ith_S(y, 0);
  NV_Ith_S(ydot, 0) = d.eq.Rate(v);
  NV_Ith_S(ydot, 1) = v;
  return std::isfinite(NV_Ith_S(ydot, 0)) ? 0 : 1;  // recoverable: CVODE retries smaller
}

int Jacobian(double /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix J, void* user, N_Vector, N_Vector,
             N_Vector) {
  const auto& d = *static_cast<const UserData*>(user);
  SM_ELEMENT_D(J, 0, 0) = d.eq.RateDerivative(NV_Ith_S(y, 0));
  SM_ELEMENT_D(J, 0, 1) = 0.0;
  SM_ELEMENT_D(J, 1, 0) = 1.0;
  SM_ELEMENT_D(J, 1, 1) = 0.0;
  return 0;
}

int SensitivityRhs(int count, double /*t*/, N_Vector y, N_Vector /*ydot*/, N_Vector* yS,
                   N_Vector* ySdot, void* user, N_Vector, N_Vector) {
  const auto& d = *static_cast<const UserData*>(user);
  const double v = NV_Ith_S(y, 0);
  const double dfdv = d.eq.RateDerivative(v);
  for (int j = 0; j < count; ++j) {
    NV_Ith_S(ySdot[j], 0) = dfdv * NV_Ith_S(yS[j], 0) + DRateDParameter(d, d.sensitivities[j], v);
    NV_Ith_S(ySdot[j], 1) = NV_Ith_S(yS[j], 0);
  }
  return 0;
}

int ReachedTarget(double /*t*/, N_Vector y, double* g, void* user) {
  g[0] = NV_Ith_S(y, 0) - static_cast<const UserData*>(user)->target_velocity;
  return 0;
}

void ErrorHandler(int /*code*/, const char* module, const char* function, char* msg, void* user) {
  *static_cast<std::string*>(user) =
      std::string(module) + "/" + function + ": " + (msg != nullptr ? msg : "");
}

const char* Name(Sensitivity s) {
  switch (s) {
    case Sensitivity::kT76:
      return "t76";
    case Sensitivity::kBMin:
      return "b_min";
    case Sensitivity::kDragScale:
      return "drag_scale";
  }
  return "?";
}

// One CVODES integrator set up for the outflow equation; owns every SUNDIALS object.
class Integrator {
 public:
  Integrator(UserData& data, const OdeOptions& options, double v_scale, double h_scale,
             const OutflowParameters& params, bool with_sensitivities)
      : data_(data), context_(detail::MakeContext()) {
    using detail::CheckCreated;
    SUNContext ctx = context_.get();
    y_.reset(CheckCreated(N_VNew_Serial(2, ctx), "N_VNew_Serial"));
    N_VConst(0.0, y_.get());
    abstol_.reset(CheckCreated(N_VNew_Serial(2, ctx), "N_VNew_Serial"));
    NV_Ith_S(abstol_.get(), 0) = options.absolute_tolerance_factor * v_scale;
    // h starts like A t^2/2, far below v_st t_scale: its absolute tolerance is set 1e6 times
    // tighter so that the relative accuracy of early path values matches that of v.
    NV_Ith_S(abstol_.get(), 1) = options.absolute_tolerance_factor * 1e-6 * h_scale;
    mem_.reset(CheckCreated(CVodeCreate(CV_BDF, ctx), "CVodeCreate"));
    void* mem = mem_.get();
    Check(CVodeSetErrHandlerFn(mem, ErrorHandler, &data_.last_message), "CVodeSetErrHandlerFn");
    Check(CVodeInit(mem, Rhs, 0.0, y_.get()), "CVodeInit");
    Check(CVodeSetUserData(mem, &data_), "CVodeSetUserData");
    Check(CVodeSVtolerances(mem, options.relative_tolerance, abstol_.get()), "CVodeSVtolerances");
    Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    matrix_.reset(CheckCreated(SUNDenseMatrix(2, 2, ctx), "SUNDenseMatrix"));
    solver_.reset(CheckCreated(SUNLinSol_Dense(y_.get(), matrix_.get(), ctx), "SUNLinSol_Dense"));
    Check(CVodeSetLinearSolver(mem, solver_.get(), matrix_.get()), "CVodeSetLinearSolver");
    Check(CVodeSetJacFn(mem, Jacobian), "CVodeSetJacFn");
    if (with_sensitivities && !data_.sensitivities.empty()) {
      const int n = static_cast<int>(data_.sensitivities.size());
      sens_ = std::make_unique<detail::VectorArray>(n, y_.get());
      for (int j = 0; j < n; ++j) N_VConst(0.0, (*sens_)[j]);
      Check(CVodeSensInit(mem, n, CV_STAGGERED, SensitivityRhs, sens_->get()), "CVodeSensInit");
      // Parameter magnitudes scale the sensitivity error test (b_min may be 0: use b).
      for (Sensitivity s : data_.sensitivities) {
        switch (s) {
          case Sensitivity::kT76:
            pbar_.push_back(*params.t76);
            break;
          case Sensitivity::kBMin:
            pbar_.push_back(params.outlet_width);
            break;
          case Sensitivity::kDragScale:
            pbar_.push_back(std::max(params.drag_scale, 1.0));
            break;
        }
      }
      Check(CVodeSetSensParams(mem, nullptr, pbar_.data(), nullptr), "CVodeSetSensParams");
      Check(CVodeSensEEtolerances(mem), "CVodeSensEEtolerances");
      Check(CVodeSetSensErrCon(mem, SUNTRUE), "CVodeSetSensErrCon");
    }
  }

  void* mem() const { return mem_.get(); }
  N_Vector y() const { return y_.get(); }
  detail::VectorArray* sensitivities() const { return sens_.get(); }
  void Check(int flag, const char* function) const {
    detail::CheckFlag(flag, function, data_.last_message);
  }

  OdeStatistics Statistics() const {
    OdeStatistics s;
    void* mem = mem_.get();
    Check(CVodeGetNumSteps(mem, &s.steps), "CVodeGetNumSteps");
    Check(CVodeGetNumRhsEvals(mem, &s.rhs_evaluations), "CVodeGetNumRhsEvals");
    Check(CVodeGetNumJacEvals(mem, &s.jacobian_evaluations), "CVodeGetNumJacEvals");
    Check(CVodeGetNumErrTestFails(mem, &s.error_test_failures), "CVodeGetNumErrTestFails");
    Check(CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures),
          "CVodeGetNumNonlinSolvConvFails");
    return s;
  }

 private:
  UserData& data_;
  detail::ContextPtr context_;
  detail::VectorPtr y_, abstol_;
  detail::CvodePtr mem_;
  detail::MatrixPtr matrix_;
  detail::SolverPtr solver_;
  std::unique_ptr<detail::VectorArray> sens_;
  std::vector<double> pbar_;
};

}  // namespace

bool OdeOptions::IsValid(std::string* error) const {
  return Check(error, relative_tolerance > 1e-15 && relative_tolerance < 1, "relative_tolerance",
               relative_tolerance, "must be in (1e-15, 1)") &&
         Check(error, absolute_tolerance_factor > 0 && absolute_tolerance_factor < 1,
               "absolute_tolerance_factor", absolute_tolerance_factor, "must be in (0, 1)") &&
         Check(error, max_steps > 0, "max_steps", max_steps, "must be > 0");
}

OutflowOde::OutflowOde(OutflowParameters params)
    : params_(std::move(params)), equation_(BuildRateEquation(params_)) {}

std::vector<std::string> OutflowOde::SensitivityParameters() const {
  std::vector<std::string> names;
  if (params_.t76) names.push_back("t76");
  names.push_back("b_min");
  names.push_back("drag_scale");
  return names;
}

namespace {

UserData MakeUserData(const OutflowParameters& params, const RateEquation& eq) {
  UserData d;
  d.eq = eq;
  OutflowParameters unit = params;
  unit.drag_scale = 1.0;
  d.unit_drag = ComputeDragCoefficients(unit);
  d.dA_dbmin = -params.gravity / params.outlet_width;
  d.t76_prescribed = params.t76.has_value();
  if (d.t76_prescribed) d.sensitivities.push_back(Sensitivity::kT76);
  d.sensitivities.push_back(Sensitivity::kBMin);
  d.sensitivities.push_back(Sensitivity::kDragScale);
  return d;
}

// Natural time scale: 1/sqrt(K^2 + Q A) (t76 of the Riccati part), bounded by the c15 term.
double TimeScale(const RateEquation& eq, double v_st) {
  const double rate = -eq.RateDerivative(v_st);  // linearised relaxation rate at v_st
  return rate > 0 ? 1.0 / rate : 1.0;
}

}  // namespace

OdeSolution OutflowOde::Solve(const std::vector<double>& times, const OdeOptions& options) const {
  RequireValid(options);
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!(times[i] >= 0) || !std::isfinite(times[i]) || (i > 0 && times[i] < times[i - 1]))
      throw Error("OutflowOde::Solve: output times must be finite, >= 0 and ascending (times[" +
                  std::to_string(i) + "] = " + std::to_string(times[i]) + ")");
  }
  OdeSolution out;
  out.t = times;
  out.v.assign(times.size(), 0.0);
  out.h.assign(times.size(), 0.0);
  UserData data = MakeUserData(params_, equation_);
  if (options.sensitivities) {
    for (Sensitivity s : data.sensitivities) out.parameter_names.push_back(Name(s));
    out.dv_dp.assign(data.sensitivities.size(), std::vector<double>(times.size(), 0.0));
    out.dh_dp.assign(data.sensitivities.size(), std::vector<double>(times.size(), 0.0));
  }
  if (!equation_.Discharges() || times.empty() || times.back() == 0.0) return out;

  const double v_st = equation_.StationaryVelocity();
  Integrator integrator(data, options, v_st, v_st * TimeScale(equation_, v_st), params_,
                        options.sensitivities);
  double t_now = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (times[i] > t_now) {
      const int flag = CVode(integrator.mem(), times[i], integrator.y(), &t_now, CV_NORMAL);
      integrator.Check(flag, "CVode");
      if (options.sensitivities)
        integrator.Check(CVodeGetSens(integrator.mem(), &t_now, integrator.sensitivities()->get()),
                         "CVodeGetSens");
    }
    out.v[i] = NV_Ith_S(integrator.y(), 0);
    out.h[i] = NV_Ith_S(integrator.y(), 1);
    if (!std::isfinite(out.v[i]) || !std::isfinite(out.h[i]))
      throw NumericalError("OutflowOde::Solve: non-finite state at t = " +
                           std::to_string(times[i]));
    if (options.sensitivities) {
      for (std::size_t j = 0; j < data.sensitivities.size(); ++j) {
        out.dv_dp[j][i] = NV_Ith_S((*integrator.sensitivities())[static_cast<int>(j)], 0);
        out.dh_dp[j][i] = NV_Ith_S((*integrator.sensitivities())[static_cast<int>(j)], 1);
      }
    }
  }
  out.statistics = integrator.Statistics();
  if (out.statistics.steps > options.max_steps)
    throw NumericalError("OutflowOde::Solve: " + std::to_string(out.statistics.steps) +
                         " steps exceed max_steps = " + std::to_string(options.max_steps));
  return out;
}

double OutflowOde::TimeToFraction(double fraction, double t_max, const OdeOptions& options) const {
  RequireValid(options);
  if (!(fraction > 0 && fraction < 1))
    throw Error("TimeToFraction: fraction = " + std::to_string(fraction) + " must be in (0, 1)");
  if (!equation_.Discharges())
    throw Error("TimeToFraction: no discharge (A <= 0), v never reaches a fraction of v_st");
  UserData data = MakeUserData(params_, equation_);
  const double v_st = equation_.StationaryVelocity();
  data.target_velocity = fraction * v_st;
  Integrator integrator(data, options, v_st, v_st * TimeScale(equation_, v_st), params_, false);
  integrator.Check(CVodeRootInit(integrator.mem(), 1, ReachedTarget), "CVodeRootInit");
  double t_ret = 0.0;
  const int flag = CVode(integrator.mem(), t_max, integrator.y(), &t_ret, CV_NORMAL);
  integrator.Check(flag, "CVode");
  if (flag != CV_ROOT_RETURN)
    throw NumericalError("TimeToFraction: v did not reach " + std::to_string(fraction) +
                         " v_st before t_max = " + std::to_string(t_max) + " s");
  return t_ret;
}

}  // namespace silo::tomas
