// The Ipopt::TNLP face of a ScaledNlp. It only delegates: bounds, starting point, evaluations
// (the physical point is recomputed only on new_x), and copies the solution out in
// finalize_solution. Evaluation time is accumulated so that callbacks and Ipopt can be told apart.
#pragma once

#include <IpTNLP.hpp>

#include <chrono>
#include <string>

#include "dockmpc/solver.hpp"
#include "nlp/scaled_nlp.hpp"

namespace dockmpc::internal {

class IpoptAdapter : public Ipopt::TNLP {
 public:
  explicit IpoptAdapter(ScaledNlp& nlp) : nlp_(nlp) {}

  // The starting point of the next solve (scaled), and whether duals come with it.
  std::vector<double>& start_primal() { return start_primal_; }
  std::vector<double>& start_constraint_multipliers() { return start_lambda_; }
  std::vector<double>& start_lower_multipliers() { return start_z_lower_; }
  std::vector<double>& start_upper_multipliers() { return start_z_upper_; }
  void reset_statistics() { callback_seconds_ = 0.0; }
  double callback_seconds() const { return callback_seconds_; }

  // Filled by finalize_solution (scaled NLP).
  Ipopt::SolverReturn final_status() const { return final_status_; }
  const std::vector<double>& final_primal() const { return final_primal_; }
  const std::vector<double>& final_constraint_multipliers() const { return final_lambda_; }
  const std::vector<double>& final_lower_multipliers() const { return final_z_lower_; }
  const std::vector<double>& final_upper_multipliers() const { return final_z_upper_; }
  double final_barrier() const { return final_barrier_; }
  double final_step_size() const { return final_step_size_; }  // the last iteration's alpha_pr

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number* g,
                         const Ipopt::Number* lambda, Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  void update(const Ipopt::Number* x, bool new_x) {
    if (new_x) nlp_.set_point(x);
  }

  ScaledNlp& nlp_;
  std::vector<double> start_primal_, start_lambda_, start_z_lower_, start_z_upper_;
  std::vector<double> final_primal_, final_lambda_, final_z_lower_, final_z_upper_;
  Ipopt::SolverReturn final_status_ = Ipopt::UNASSIGNED;
  double callback_seconds_ = 0.0;
  double final_barrier_ = 0.0;
  double final_step_size_ = 0.0;
};

}  // namespace dockmpc::internal
