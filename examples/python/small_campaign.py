"""A small campaign from Python: each run drawn from the spec (the same run as `dockmpc campaign`
flies), flown, and tallied; then, for a campaign the CLI ran, its report as a dict.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/small_campaign.py SPEC.json [RUNS] [CAMPAIGN_FOLDER]
"""
import sys

import dockmpc

spec = dockmpc.load_campaign_spec(sys.argv[1])
runs = int(sys.argv[2]) if len(sys.argv) > 2 else spec.runs
docked = 0
for index in range(runs):
    scenario, drawn = spec.draw(index)
    _, summary = dockmpc.run_closed_loop(scenario)
    docked += summary["docked"]
    fault = drawn.get("fault")
    print(f"run {index}: docked {summary['docked']}, hull clearance {summary['min_hull_distance_m']:.2f} m, "
          f"fault {fault['thruster'] + ' ' + fault['mode'] if fault else 'none'}")
print(f"{spec.name}: {docked} of {runs} docked")
if len(sys.argv) > 3:
    report = dockmpc.campaign_report(sys.argv[3])
    print(f"report of {sys.argv[3]}: {report['success']['count']} of {report['runs']} succeeded "
          f"(95 % interval {100 * report['success']['ci95'][0]:.1f}-{100 * report['success']['ci95'][1]:.1f} %), "
          f"{report['hull_violations']} hull violations")
