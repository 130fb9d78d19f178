// Embeds the header-only model the way another optimiser would: Northern Clipper's dynamics, its
// analytic Jacobian and the Legendre collocation scheme, without the library.
#include <dockmpc/model/collocation.hpp>
#include <dockmpc/model/dynamics_derivatives.hpp>
#include <dockmpc/model/vessel_model.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const dockmpc::VesselModel model(dockmpc::northern_clipper());
  Eigen::VectorXd x(model.state_size()), u(model.control_size());
  x << 10.0, -5.0, 0.4, 1.2, -0.3, 0.01, 0.5, -0.8;
  u << 1.0e6, 0.7e6, -0.4e6, 0.05, -0.05;
  const Eigen::Vector3d bias(5e4, -2e4, 1e6);

  // The analytic Jacobian against central differences of the model itself.
  dockmpc::StateMatrix dfdx;
  dockmpc::StateByControl dfdu;
  dockmpc::dynamics_jacobian(model, x, u, bias, dfdx, dfdu);
  double worst = 0.0;
  for (int i = 0; i < x.size(); ++i) {
    const double step = 1e-6 * std::max(1.0, std::abs(x(i)));
    Eigen::VectorXd plus = x, minus = x;
    plus(i) += step;
    minus(i) -= step;
    const Eigen::VectorXd difference =
        (model.state_derivative(plus, u, bias) - model.state_derivative(minus, u, bias)) / (2.0 * step);
    worst = std::max(worst, (difference - dfdx.col(i)).cwiseAbs().maxCoeff());
  }

  // The collocation scheme differentiates a cubic exactly at degree 3.
  const dockmpc::CollocationScheme scheme(3);
  double collocation_error = 0.0;
  for (int j = 0; j <= 3; ++j) {
    double slope = 0.0;
    for (int r = 0; r <= 3; ++r) slope += scheme.derivative(r, j) * std::pow(scheme.point(r), 3);
    collocation_error = std::max(collocation_error, std::abs(slope - 3.0 * std::pow(scheme.point(j), 2)));
  }

  // A model of another scalar from the same parameters gives the same numbers.
  const dockmpc::BasicVesselModel<long double> precise = model.cast<long double>();
  const double cast_error = (precise.state_derivative(x.cast<long double>(), u.cast<long double>(),
                                                      bias.cast<long double>())
                                 .cast<double>() -
                             model.state_derivative(x, u, bias))
                                .cwiseAbs()
                                .maxCoeff();

  std::printf("jacobian vs differences %.3g, collocation %.3g, long double vs double %.3g\n", worst,
              collocation_error, cast_error);
  // About twenty times what was measured (5.3e-11, 4.4e-16, 2.8e-17).
  if (!(worst < 1e-9) || !(collocation_error < 1e-14) || !(cast_error < 1e-15)) return 1;
  std::printf("model consumer ok\n");
  return 0;
}
