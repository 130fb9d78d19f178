#include "ipopt/ipopt_adapter.hpp"

#include <IpIpoptData.hpp>

#include <algorithm>
#include <cmath>

namespace dockmpc::internal {
namespace {

// Ipopt's default nlp_lower_bound_inf / nlp_upper_bound_inf are -1e19 / 1e19.
double ipopt_bound(double value) {
  if (value == kInfinity) return 2e19;
  if (value == -kInfinity) return -2e19;
  return value;
}

// Adds the wall time of its scope to a counter.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// Hands a recorded pattern to Ipopt; false if Ipopt expects another size.
bool copy_pattern(const SparsityPattern& pattern, Ipopt::Index count, Ipopt::Index* rows, Ipopt::Index* cols) {
  if (count != pattern.size()) return false;
  std::copy(pattern.rows.begin(), pattern.rows.end(), rows);
  std::copy(pattern.cols.begin(), pattern.cols.end(), cols);
  return true;
}

}  // namespace

bool IpoptAdapter::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                                IndexStyleEnum& index_style) {
  n = nlp_.variable_count();
  m = nlp_.constraint_count();
  nnz_jac_g = nlp_.jacobian_pattern().size();
  nnz_h_lag = nlp_.hessian_pattern().size();
  index_style = C_STYLE;
  return true;
}

bool IpoptAdapter::get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                                   Ipopt::Number* g_l, Ipopt::Number* g_u) {
  nlp_.bounds(x_l, x_u, g_l, g_u);
  std::transform(x_l, x_l + n, x_l, ipopt_bound);
  std::transform(x_u, x_u + n, x_u, ipopt_bound);
  std::transform(g_l, g_l + m, g_l, ipopt_bound);
  std::transform(g_u, g_u + m, g_u, ipopt_bound);
  return true;
}

bool IpoptAdapter::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                                      Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) {
  if (init_x) {
    if (static_cast<Ipopt::Index>(start_primal_.size()) != n) return false;
    std::copy(start_primal_.begin(), start_primal_.end(), x);
  }
  if (init_z) {
    if (static_cast<Ipopt::Index>(start_z_lower_.size()) != n || static_cast<Ipopt::Index>(start_z_upper_.size()) != n)
      return false;
    std::copy(start_z_lower_.begin(), start_z_lower_.end(), z_L);
    std::copy(start_z_upper_.begin(), start_z_upper_.end(), z_U);
  }
  if (init_lambda) {
    if (static_cast<Ipopt::Index>(start_lambda_.size()) != m) return false;
    std::copy(start_lambda_.begin(), start_lambda_.end(), lambda);
  }
  return true;
}

bool IpoptAdapter::eval_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) {
  ScopedTimer timer(callback_seconds_);
  update(x, new_x);
  obj_value = nlp_.objective();
  return std::isfinite(obj_value);
}

bool IpoptAdapter::eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) {
  ScopedTimer timer(callback_seconds_);
  update(x, new_x);
  nlp_.gradient(grad_f);
  return true;
}

bool IpoptAdapter::eval_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Number* g) {
  ScopedTimer timer(callback_seconds_);
  update(x, new_x);
  nlp_.constraints(g);
  return true;
}

bool IpoptAdapter::eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Index nele_jac,
                              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  ScopedTimer timer(callback_seconds_);
  if (values == nullptr) return copy_pattern(nlp_.jacobian_pattern(), nele_jac, iRow, jCol);
  update(x, new_x);
  return nlp_.jacobian_values(values);
}

bool IpoptAdapter::eval_h(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index,
                          const Ipopt::Number* lambda, bool, Ipopt::Index nele_hess, Ipopt::Index* iRow,
                          Ipopt::Index* jCol, Ipopt::Number* values) {
  ScopedTimer timer(callback_seconds_);
  if (values == nullptr) return copy_pattern(nlp_.hessian_pattern(), nele_hess, iRow, jCol);
  update(x, new_x);
  return nlp_.hessian_values(obj_factor, lambda, values);
}

void IpoptAdapter::finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                                     const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                                     const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number,
                                     const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) {
  final_status_ = status;
  final_barrier_ = ip_data ? ip_data->curr_mu() : 0.0;
  final_step_size_ = ip_data ? ip_data->info_alpha_primal() : 0.0;
  final_primal_.assign(x, x + n);
  final_z_lower_.assign(z_L, z_L + n);
  final_z_upper_.assign(z_U, z_U + n);
  final_lambda_.assign(lambda, lambda + m);
}

}  // namespace dockmpc::internal
