// The scenario reader on arbitrary bytes: it returns a scenario or throws ScenarioError whose
// message starts with the source's name and names a field; nothing else (no crash, no other
// exception type, no hang).
#include <cstddef>
#include <cstdint>
#include <string>

#include "dockmpc/scenario.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using dockmpc::fuzz::expect;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dockmpc::Scenario scenario = dockmpc::parse_scenario(text, "<fuzz>");
    expect(scenario.initial_state.allFinite(), "an accepted scenario has a non-finite start state");
    // A region, or land to compute regions from.
    if (scenario.controller.regions.source == dockmpc::RegionSource::kGiven)
      expect(scenario.problem.region.size() >= 3, "an accepted scenario has a region of fewer than 3 vertices");
    else
      expect(!scenario.problem.land.empty(), "an accepted scenario computes regions from no land");
    for (const dockmpc::LandPolygon& land : scenario.problem.land)
      expect(land.vertices.size() >= 3, "an accepted scenario has land of fewer than 3 vertices");
  } catch (const dockmpc::ScenarioError& e) {
    const std::string message = e.what();
    expect(message.rfind("<fuzz>: ", 0) == 0, "a rejection does not name the source: " + message);
    expect(message.size() > 10, "a rejection says nothing: " + message);
  } catch (const std::exception& e) {
    dockmpc::fuzz::defect(std::string("unexpected exception type: ") + e.what());
  }
  return 0;
}
