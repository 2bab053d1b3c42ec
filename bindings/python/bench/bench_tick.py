"""One engine tick of the NAO's four-phase slot walk (examples/nao/four_phase_walk.xml), three ways
in one run on one machine:

- `mdlc.Engine.tick` from Python, the call included (NumPy angles in, the engine's arrays out);
- the same tick in Rust, no Python in the loop (the native baseline, `Engine._native_ticks`);
- a plain Python implementation of the same slot interpolation, written for this benchmark: the
  slots read once from the XML, then per tick each commanded joint's sine interpolation from the
  angle measured at the slot's start, clamped to its range, and its PID with the engine's
  anti-windup and speed clamp (what a team's Python runtime does each cycle, as FCPCodebase's
  slot engine does; no command string is written, by either).

    python bindings/python/bench/bench_tick.py [SLOT_BEHAVIOR] [--ticks N]

Prints microseconds per tick (the best of 5 repeats) and the ratios. docs/performance.md keeps
the figures; the goal is the Python call at most 5 µs per tick and at least 20 times faster than
the plain Python one.
"""

import argparse
import math
import pathlib
import re
import time
import xml.etree.ElementTree as ET

import numpy as np

import mdlc

ROOT = pathlib.Path(__file__).resolve().parents[3]
WALK = ROOT / "examples/nao/four_phase_walk.xml"
CYCLE = 0.02


class PlainSlots:
    """Slot behaviors in plain Python, as the engine runs them (docs/semantics.md): phases of
    moves, each joint's target a sine interpolation from the angle measured at the phase's start
    to its move's angle over the slot's duration, clamped to the joint's range; joints keep the
    last target they were given; each commanded joint's PID (seed eq. 5.8, the anti-windup and
    the speed clamp of src/vm/pid.rs) gives its velocity command."""

    def __init__(self, path, joints, limits, params, gains):
        text = pathlib.Path(path).read_text()
        ids = {name: str(i) for i, name in enumerate(joints)}
        text = re.sub(r"&(\w+);", lambda m: ids[m.group(1)], text)
        def value(v, default=None):
            if v is None:
                return default
            sign, name = (-1.0, v[1:]) if v.startswith("-$") else (1.0, v)
            return sign * params[name[1:]] if name.startswith("$") else float(v)

        root = ET.fromstring(text)
        self.slots = []
        for slot in root.iter("slot"):
            moves = [
                (int(m.get("id")), value(m.get("angle")), (value(m.get("kp"), gains[0]), value(m.get("ki"), gains[1]), value(m.get("kd"), gains[2])))
                for m in slot.iter("move")
            ]
            self.slots.append((value(slot.get("delta")) / 1000.0, moves))
        n = len(joints)
        self.limits = limits
        self.start = [0.0] * n
        self.goal = [None] * n
        self.gain = [gains] * n
        self.integral = [0.0] * n
        self.prev = [None] * n
        self.phase, self.t, self.begin = 0, 0.0, True
        self.targets = [0.0] * n
        self.velocities = [0.0] * n
        self.commands = [0.0] * n
        self.active = [False] * n

    def tick(self, angles):
        delta, moves = self.slots[self.phase]
        if self.begin:
            for j, angle, gains in moves:
                self.start[j] = angles[j]
                self.goal[j] = angle
                self.gain[j] = gains
                self.active[j] = True
            self.begin = False
        self.t += CYCLE
        s = min(self.t / delta, 1.0)
        w = (1.0 - math.cos(math.pi * s)) / 2.0
        dw = math.pi / (2.0 * delta) * math.sin(math.pi * s) if s < 1.0 else 0.0
        for j in range(len(angles)):
            goal = self.goal[j]
            if goal is None:
                continue
            lo, hi, speed = self.limits[j]
            span = goal - self.start[j]
            target = self.start[j] + span * w
            if target < lo or target > hi:
                target, velocity = min(max(target, lo), hi), 0.0
            else:
                velocity = span * dw
            self.targets[j], self.velocities[j] = target, velocity
            # The PID, in radians (src/vm/pid.rs).
            kp, ki, kd = self.gain[j]
            e = math.radians(target - angles[j])
            if not math.isfinite(e):
                continue
            limit = math.radians(speed)
            d = (e - self.prev[j]) / CYCLE if self.prev[j] is not None else 0.0
            pd = kp * e + kd * d
            before = pd + ki * self.integral[j]
            integral = self.integral[j] + CYCLE * e
            if (before > limit and e > 0.0) or (before < -limit and e < 0.0) or not math.isfinite(integral):
                integral = self.integral[j]
            if ki != 0.0:
                bound = limit / abs(ki)
                integral = min(max(integral, -bound), bound)
            u = math.degrees(pd + ki * integral)
            if not math.isfinite(u):
                continue
            self.integral[j], self.prev[j] = integral, e
            self.commands[j] = min(max(u, -speed), speed)
        if self.t >= delta - 1e-9:
            self.phase = (self.phase + 1) % len(self.slots)
            self.t = 0.0
            self.begin = True
        return self.targets, self.commands


def best_of(repeats, ticks, run):
    best = math.inf
    for _ in range(repeats):
        began = time.perf_counter()
        run(ticks)
        best = min(best, time.perf_counter() - began)
    return best / ticks * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("behavior", nargs="?", default=str(WALK), help="a slot behavior (default: the four-phase walk)")
    ap.add_argument("--ticks", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    path = pathlib.Path(args.behavior)
    walk = mdlc.compile(path)
    engine = mdlc.Engine(walk)
    angles = np.zeros(len(engine.joints))
    params = walk.params

    def python_call(n):
        # From a restart whenever the behavior is over, as the native loop does.
        tick = engine.tick
        for k in range(n):
            if engine.done:
                engine.restart()
            tick(k * CYCLE, angles)

    def native(n):
        engine._native_ticks(n, angles)

    plain = PlainSlots(path, walk.joints, walk.limits, params, gains=(8.0, 0.0, 0.0))
    plain_angles = [0.0] * len(walk.joints)

    def plain_python(n):
        tick = plain.tick
        for _ in range(n):
            tick(plain_angles)

    python_us = best_of(args.repeats, args.ticks, python_call)
    native_us = best_of(args.repeats, args.ticks, native)
    plain_us = best_of(args.repeats, max(args.ticks // 10, 1), plain_python)
    print(f"one tick of {path.name} ({len(walk.joints)} joints), best of {args.repeats}:")
    print(f"  mdlc.Engine.tick from Python: {python_us:8.3f} µs")
    print(f"  the same tick in Rust:        {native_us:8.3f} µs  (the call costs {python_us - native_us:.3f} µs)")
    print(f"  plain Python slots:           {plain_us:8.3f} µs  ({plain_us / python_us:.1f} times the Python call)")


if __name__ == "__main__":
    main()
