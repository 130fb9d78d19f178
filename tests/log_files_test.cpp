// The CSV log of `dockmpc dock --log`: every field of every row written whole, the longest
// status name and large numbers included.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "cli/log_files.hpp"
#include "dockmpc/problem.hpp"

namespace dockmpc {
namespace {

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');) out.push_back(field);
  return out;
}

TEST(LogFiles, ASafeStopRowKeepsEveryFieldWhole) {
  const VesselModel model(northern_clipper());
  ClosedLoopRun run;
  Sample sample;
  sample.time = 315.0;
  sample.state = Eigen::VectorXd::Constant(model.state_size(), -123456.789);
  sample.command.forces = Eigen::VectorXd::Constant(model.thruster_count(), -1.5e6);
  sample.command.azimuth_rates = Eigen::VectorXd::Constant(model.azimuth_count(), -0.0123);
  sample.status = ControllerStatus::kInvalidMeasurement;  // the longest status name
  sample.iterations = 225;
  sample.own_solve_iterations = 17;
  sample.left_region_recovery = true;
  sample.solve_time_s = 12.604917;
  sample.feedback_latency_s = 12.604928807;
  sample.plan_slack_m = 71.1234;
  sample.region_stage = 14;
  sample.route_progress_m = 1222.98;  // cut to "22" by the old 48-character buffer (breakwater run 68's log)
  sample.disturbance_estimate = Eigen::Vector3d(-1.23456e7, 2.0e-9, 3.0);
  run.samples.push_back(sample);
  const std::string csv = cli::closed_loop_csv(model, run);
  std::stringstream lines(csv);
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  const std::vector<std::string> names = fields(header), values = fields(row);
  ASSERT_EQ(names.size(), values.size()) << row;
  auto value = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return values[i];
    return std::string("<no column " + name + ">");
  };
  EXPECT_EQ(value("status"), "invalid_measurement");
  EXPECT_EQ(value("iterations"), "225");
  EXPECT_EQ(value("own_solve_iterations"), "17");
  EXPECT_EQ(value("recovery"), "left_region");
  EXPECT_EQ(value("solve_time_s"), "12.604917");
  EXPECT_EQ(value("feedback_latency_s"), "12.604928807");
  EXPECT_EQ(value("plan_slack_m"), "71.1234");
  EXPECT_EQ(value("region_stage"), "14");
  EXPECT_EQ(value("route_progress_m"), "1222.980");
  EXPECT_EQ(value("bias_north_n"), "-1.23456e+07");
  EXPECT_EQ(value("true_bias_moment_nm"), "0");
  EXPECT_EQ(value("x"), "-123456.789");
  EXPECT_EQ(value("f1"), "-1500000");
}

// The recovery column names each recovery; a new corridor after a long safe stop is "corridor".
TEST(LogFiles, TheRecoveryColumnNamesANewCorridor) {
  const VesselModel model(northern_clipper());
  ClosedLoopRun run;
  Sample sample;
  sample.state = Eigen::VectorXd::Zero(model.state_size());
  sample.command.forces = Eigen::VectorXd::Zero(model.thruster_count());
  sample.command.azimuth_rates = Eigen::VectorXd::Zero(model.azimuth_count());
  for (int which = 0; which < 3; ++which) {
    sample.corridor_replanned = which == 1;
    sample.failure_recovery = which == 2;
    run.samples.push_back(sample);
  }
  std::stringstream lines(cli::closed_loop_csv(model, run));
  std::string header, row;
  std::getline(lines, header);
  const std::vector<std::string> names = fields(header);
  const auto column = std::find(names.begin(), names.end(), "recovery") - names.begin();
  ASSERT_LT(column, static_cast<long>(names.size()));
  std::vector<std::string> recoveries;
  while (std::getline(lines, row)) recoveries.push_back(fields(row).at(column));
  EXPECT_EQ(recoveries, (std::vector<std::string>{"none", "corridor", "failure"}));
}

}  // namespace
}  // namespace dockmpc
