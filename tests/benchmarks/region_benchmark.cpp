// Benchmarks of the regions computed from land (docs/benchmarks.md, "Regions from land"): a safe
// region at the start of each harbour, the same in a harbour of a few hundred land vertices (the
// pier harbour with its shores drawn as wavy lines), a region from a 360-beam scan, the scan
// itself, and a whole corridor.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "dockmpc/corridor.hpp"
#include "dockmpc/range_sensor.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/vessel.hpp"

namespace {

const char* const kHarbours[] = {"trondheim", "lundevagen", "pier"};

dockmpc::Scenario harbour(int index) {
  return dockmpc::load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + kHarbours[index] + ".json");
}

// Every land edge split into pieces of about `spacing` metres, moved off the line by a wave of 2 m
// (outwards and inwards alike), so that the land keeps its shape with many more vertices.
std::vector<dockmpc::LandPolygon> wavy(const std::vector<dockmpc::LandPolygon>& land, double spacing) {
  std::vector<dockmpc::LandPolygon> out;
  for (const dockmpc::LandPolygon& piece : land) {
    dockmpc::LandPolygon w{piece.name, {}};
    const auto& v = piece.vertices;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Eigen::Vector2d a = v[i], b = v[(i + 1) % v.size()];
      const int pieces = std::max(1, static_cast<int>((b - a).norm() / spacing));
      const Eigen::Vector2d normal = Eigen::Vector2d((b - a).y(), -(b - a).x()).normalized();
      for (int k = 0; k < pieces; ++k)
        w.vertices.push_back(a + (b - a) * k / pieces + (k == 0 ? 0.0 : 2.0 * std::sin(0.7 * k)) * normal);
    }
    out.push_back(w);
  }
  return out;
}

int vertex_count(const std::vector<dockmpc::LandPolygon>& land) {
  int n = 0;
  for (const auto& piece : land) n += static_cast<int>(piece.vertices.size());
  return n;
}

// range(0): the harbour; range(1): 0 its land as drawn, else the wavy land with pieces of range(1) metres.
void BM_SafeRegionAtStart(benchmark::State& state) {
  const dockmpc::Scenario s = harbour(static_cast<int>(state.range(0)));
  const std::vector<dockmpc::LandPolygon> land = state.range(1) == 0 ? s.problem.land : wavy(s.problem.land, state.range(1));
  const auto boundary = dockmpc::VesselModel(s.problem.vessel).safety_boundary();
  const auto seed = dockmpc::placed(boundary, s.initial_state.head<3>());
  int faces = 0;
  for (auto _ : state) {
    const dockmpc::ConvexRegion region = dockmpc::safe_region(land, seed, s.problem.dock_pose.head<2>());
    faces = region.face_count();
    benchmark::DoNotOptimize(faces);
  }
  state.counters["land_vertices"] = vertex_count(land);
  state.counters["faces"] = faces;
  state.SetLabel(kHarbours[state.range(0)]);
}
BENCHMARK(BM_SafeRegionAtStart)
    ->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({2, 20})->Args({2, 8})
    ->Unit(benchmark::kMillisecond);

void BM_ScanAndSensedRegion(benchmark::State& state) {
  const dockmpc::Scenario s = harbour(static_cast<int>(state.range(0)));
  const auto boundary = dockmpc::VesselModel(s.problem.vessel).safety_boundary();
  const Eigen::Vector3d pose = s.initial_state.head<3>();
  const dockmpc::RangeSensorOptions sensor;
  dockmpc::SafeRegionOptions options;
  options.clearance = 2.0;
  dockmpc::RangeScan scan;
  double scan_s = 0.0, region_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    dockmpc::scan_land(s.problem.land, pose.head<2>(), sensor, scan);
    const auto t1 = std::chrono::steady_clock::now();
    const dockmpc::ConvexRegion region =
        dockmpc::safe_region_from_scan(scan, dockmpc::placed(boundary, pose), s.problem.dock_pose.head<2>(), options);
    const auto t2 = std::chrono::steady_clock::now();
    scan_s += std::chrono::duration<double>(t1 - t0).count();
    region_s += std::chrono::duration<double>(t2 - t1).count();
    benchmark::DoNotOptimize(region.face_count());
  }
  state.counters["scan_ms"] = 1e3 * scan_s / state.iterations();
  state.counters["region_ms"] = 1e3 * region_s / state.iterations();
  state.counters["beams"] = sensor.beams;
  state.SetLabel(kHarbours[state.range(0)]);
}
BENCHMARK(BM_ScanAndSensedRegion)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_Corridor(benchmark::State& state) {
  const dockmpc::Scenario s = harbour(static_cast<int>(state.range(0)));
  const auto boundary = dockmpc::VesselModel(s.problem.vessel).safety_boundary();
  std::size_t regions = 0;
  for (auto _ : state) {
    const dockmpc::Corridor corridor =
        dockmpc::plan_corridor(s.problem.land, boundary, s.initial_state.head<3>(), s.problem.dock_pose);
    regions = corridor.regions.size();
    benchmark::DoNotOptimize(regions);
  }
  state.counters["regions"] = static_cast<double>(regions);
  state.SetLabel(kHarbours[state.range(0)]);
}
BENCHMARK(BM_Corridor)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
