#include "cli/log_files.hpp"

#include <cstdio>
#include <stdexcept>

namespace dockmpc::cli {
namespace {

// One printf-formatted field (measured: status, timings, slack, stage and progress formatted
// together overflowed a 48-character buffer on safe-stop rows and cut the route progress
// 222.98 m to "22").
template <class... Arguments>
void append(std::string& csv, const char* format, Arguments... arguments) {
  char field[64];
  const int length = std::snprintf(field, sizeof field, format, arguments...);
  if (length < 0 || length >= static_cast<int>(sizeof field))
    throw std::logic_error(std::string("a CSV field does not fit its buffer: format ") + format);
  csv += field;
}

// Which recovery re-planned this step from other guesses (ControllerOutput's flags), "corridor"
// for a new corridor after a long safe stop, or "none".
const char* recovery_name(const Sample& sample) {
  if (sample.corridor_replanned) return "corridor";
  if (sample.stall_recovery) return "stall";
  if (sample.left_region_recovery) return "left_region";
  if (sample.failure_recovery) return "failure";
  if (sample.reach_recovery) return "reach";
  return "none";
}

}  // namespace

std::string trajectory_header(const VesselModel& model) {
  std::string header = "t,x,y,psi,u,v,r";
  for (int a = 0; a < model.azimuth_count(); ++a) header += ",alpha" + std::to_string(a + 1);
  for (int i = 0; i < model.thruster_count(); ++i) header += ",f" + std::to_string(i + 1);
  for (int a = 0; a < model.azimuth_count(); ++a) header += ",omega" + std::to_string(a + 1);
  return header;
}

std::string trajectory_csv(const VesselModel& model, const Trajectory& t) {
  std::string csv = trajectory_header(model) + "\n";
  for (int row = 0; row < t.time.size(); ++row) {
    append(csv, "%.10g", t.time(row));
    for (int c = 0; c < t.states.cols(); ++c) append(csv, ",%.12g", t.states(row, c));
    for (int c = 0; c < t.controls.cols(); ++c) append(csv, ",%.12g", t.controls(row, c));
    csv += '\n';
  }
  return csv;
}

std::string closed_loop_csv(const VesselModel& model, const ClosedLoopRun& run) {
  std::string csv = trajectory_header(model) +
                    ",status,iterations,solve_time_s,feedback_latency_s,plan_slack_m,region_stage,route_progress_m,"
                    "bias_north_n,bias_east_n,bias_moment_nm,true_bias_north_n,true_bias_east_n,true_bias_moment_nm,"
                    "own_solve_iterations,recovery\n";
  for (const Sample& sample : run.samples) {
    append(csv, "%.6f", sample.time);
    for (int i = 0; i < sample.state.size(); ++i) append(csv, ",%.10g", sample.state(i));
    for (int i = 0; i < sample.command.forces.size(); ++i) append(csv, ",%.10g", sample.command.forces(i));
    for (int i = 0; i < sample.command.azimuth_rates.size(); ++i) append(csv, ",%.10g", sample.command.azimuth_rates(i));
    append(csv, ",%s", to_string(sample.status));
    append(csv, ",%d", sample.iterations);
    append(csv, ",%.6f", sample.solve_time_s);
    append(csv, ",%.9f", sample.feedback_latency_s);
    append(csv, ",%.4f", sample.plan_slack_m);
    append(csv, ",%d", sample.region_stage);
    append(csv, ",%.3f", sample.route_progress_m);
    for (const Eigen::Vector3d* bias : {&sample.disturbance_estimate, &sample.disturbance_true})
      for (int i = 0; i < 3; ++i) append(csv, ",%.6g", (*bias)(i));
    append(csv, ",%d", sample.own_solve_iterations);
    append(csv, ",%s", recovery_name(sample));
    csv += "\n";
  }
  return csv;
}

}  // namespace dockmpc::cli
