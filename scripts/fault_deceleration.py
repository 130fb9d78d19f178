#!/usr/bin/env python3
"""What Northern Clipper can stop with after a single thruster failure (docs/formulation.md,
"A speed envelope that survives a lost thruster").

For each lost thruster and each body direction (30 deg steps), the largest force the remaining
thrusters can hold along that direction with no yaw moment and (within 2 % of one azimuth's
limit) no force across it: azimuth angles searched within +-170 deg, forces on a 5 % grid, the
tunnel (when left) cancelling the azimuths' moment. A coarse search, not an optimiser: the forces
it finds are reachable, the true largest may be somewhat larger.

    python3 scripts/fault_deceleration.py
"""
import itertools
import math

MASS = 6000e3
WEIGHT = MASS * 9.8
AZIMUTH_MAX = WEIGHT / 30.0
TUNNEL_MAX = WEIGHT / 60.0
SURGE_MASS, SWAY_MASS = 1.1274 * MASS, 1.8902 * MASS
AZIMUTHS = [(-35.0, 7.0), (-35.0, -7.0)]
TUNNEL_X = 35.0
NAMES = ["azimuth_1", "azimuth_2", "tunnel_3"]


def column(angle, position):
    return math.cos(angle), math.sin(angle), position[0] * math.sin(angle) - position[1] * math.cos(angle)


def largest_force(direction, lost):
    along, across = (math.cos(direction), math.sin(direction)), (-math.sin(direction), math.cos(direction))
    working = [i for i in range(2) if i != lost]
    tunnel = lost != 2
    step = 1 if len(working) == 1 else 5
    angles = [math.radians(a) for a in range(-170, 171, step)]
    forces = [AZIMUTH_MAX * k / 20 for k in range(21)]
    best = 0.0
    for chosen in itertools.product(angles, repeat=len(working)):
        for thrust in itertools.product(forces, repeat=len(working)):
            x = y = moment = 0.0
            for i, angle, f in zip(working, chosen, thrust):
                cx, cy, cn = column(angle, AZIMUTHS[i])
                x, y, moment = x + f * cx, y + f * cy, moment + f * cn
            if tunnel:
                cancel = -moment / TUNNEL_X
                if abs(cancel) > TUNNEL_MAX:
                    continue
                y += cancel
            elif abs(moment) > 1e3:
                continue
            if abs(x * across[0] + y * across[1]) > 0.02 * AZIMUTH_MAX:
                continue
            best = max(best, x * along[0] + y * along[1])
    return best


def main():
    for lost in range(3):
        worst = math.inf
        for degrees in range(0, 360, 30):
            d = math.radians(degrees)
            force = largest_force(d, lost)
            deceleration = force / math.hypot(SURGE_MASS * math.cos(d), SWAY_MASS * math.sin(d))
            worst = min(worst, deceleration)
            print(f"{NAMES[lost]} lost, body direction {degrees:3d} deg: {force / 1e6:5.2f} MN, {deceleration:.3f} m/s^2")
        print(f"{NAMES[lost]} lost: worst {worst:.3f} m/s^2")


if __name__ == "__main__":
    main()
