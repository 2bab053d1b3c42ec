"""A complete, minimal SimSpark agent for the NAO that runs an mdlc behavior with the mdlc Python
package: its own socket code and perception parsing, mdlc's engine for the motion.

It connects to a SimSpark rcssserver3d 0.7.3 (for instance one started by `mdlc serve
simspark`, which prints its agent and monitor ports), creates a NAO, beams it behind the ball,
runs a preparation and a kick for their whole duration, and prints what it measured itself: the
ball's distance as its camera sees it after the kick (before it, the ball lies below the
camera's view, before the right foot), and whether the robot is still upright.

    pip install ./bindings/python
    mdlc serve simspark          # prints: simspark (pid N, ...): agents 127.0.0.1:A, monitors 127.0.0.1:M
    python examples/python/agent.py --agent 127.0.0.1:A --monitor 127.0.0.1:M

Protocol facts used (docs/servers.md): frames are a 4-byte big-endian length and S-expressions;
joint angles come as `(HJ (n hj1) (ax 17.19))` in degrees; effectors take `(he1 <rad/s>)`; in
sync mode every cycle ends with `(syn)`; the ball is `(B (pol <m> <deg> <deg>))` in `See`.
"""

import argparse
import math
import pathlib
import re
import socket
import struct
import sys

import mdlc

ROOT = pathlib.Path(__file__).resolve().parents[2]
CYCLE = 0.02

HJ = re.compile(rb"\(HJ \(n (\w+)\) \(ax (-?[\d.]+)\)\)")
TIME = re.compile(rb"\(time \(now (-?[\d.]+)\)\)")
GYR = re.compile(rb"\(GYR \(n torso\) \(rt (-?[\d.]+) (-?[\d.]+) (-?[\d.]+)\)\)")
ACC = re.compile(rb"\(ACC \(n torso\) \(a (-?[\d.]+) (-?[\d.]+) (-?[\d.]+)\)\)")
FRP = re.compile(rb"\(FRP \(n (\w+)\) \(c [^)]*\) \(f (-?[\d.]+) (-?[\d.]+) (-?[\d.]+)\)\)")
BALL = re.compile(rb"\(B \(pol (-?[\d.]+) (-?[\d.]+) (-?[\d.]+)\)\)")
PLAY_MODE = re.compile(rb"\(pm (\w+)\)")


class Connection:
    """A SimSpark TCP connection: length-prefixed frames both ways."""

    def __init__(self, address):
        host, port = address.rsplit(":", 1)
        self.sock = socket.create_connection((host, int(port)), timeout=30)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def send(self, text):
        data = text.encode("ascii")
        if not data:
            raise ValueError("never send an empty frame")
        self.sock.sendall(struct.pack(">I", len(data)) + data)

    def receive(self):
        (length,) = struct.unpack(">I", self._exactly(4))
        return self._exactly(length)

    def _exactly(self, n):
        chunks = []
        while n > 0:
            chunk = self.sock.recv(n)
            if not chunk:
                raise ConnectionError("the server closed the connection")
            chunks.append(chunk)
            n -= len(chunk)
        return b"".join(chunks)

    def close(self):
        self.sock.close()


class Perception:
    """What one perception says, by tag (the order of the parts is not relied on)."""

    def __init__(self, frame):
        t = TIME.search(frame)
        self.time = float(t.group(1)) if t else None
        self.angles = {name.decode(): float(value) for name, value in HJ.findall(frame)}
        self.gyro = tuple(map(float, GYR.search(frame).groups())) if GYR.search(frame) else None
        self.acc = tuple(map(float, ACC.search(frame).groups())) if ACC.search(frame) else None
        self.feet = {name.decode(): float(fz) for name, _, _, fz in FRP.findall(frame)}
        b = BALL.search(frame)
        self.ball = float(b.group(1)) if b else None
        m = PLAY_MODE.search(frame)
        self.play_mode = m.group(1).decode() if m else None


def sensor_values(names, p, last):
    """The engine's sensors from a perception, by name (`gyro.x`, `acc.z`, `frp.lf`, ...):
    SimSpark's own values and frames; what a perception lacks keeps its last value."""
    for i, name in enumerate(names):
        group, _, part = name.partition(".")
        axis = "xyz".find(part)
        if group == "gyro" and p.gyro:
            last[i] = p.gyro[axis]
        elif group == "acc" and p.acc:
            last[i] = p.acc[axis]
        elif group in ("frp", "touch"):
            last[i] = p.feet.get(part, 0.0)  # FRP is sent only while in contact
    return last


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agent", required=True, help="the server's agent port, HOST:PORT")
    ap.add_argument("--monitor", required=True, help="the server's monitor port, HOST:PORT (to kick off)")
    ap.add_argument("--behavior", default=str(ROOT / "examples/nao/kick_simspark.xml"))
    ap.add_argument("--prep", default=str(ROOT / "examples/nao/stand.xml"), help="run first ('' for none)")
    ap.add_argument("--seconds", type=float, default=4.0, help="how long to watch the ball after the behavior")
    args = ap.parse_args()

    main_behavior = mdlc.compile(args.behavior, robot="nao")
    prep = mdlc.compile(args.prep, robot="nao") if args.prep else None
    engine = mdlc.Engine(main_behavior, prep=prep)
    perceptors = main_behavior.perceptors
    effectors = main_behavior.effectors
    angles = [0.0] * len(engine.joints)
    sensors = [0.0] * len(engine.sensors)

    agent = Connection(args.agent)
    agent.send("(scene rsg/agent/nao/nao_hetero.rsg 0)")
    agent.receive()
    agent.send("(init (unum 1)(teamname mdlcPython))")

    # Behind the ball (at the centre spot), which lies before the right foot, facing the goal.
    beam = "(beam -0.17 0.055 0)"
    cycles, ball, acc = 0, None, None
    ended_at = None
    while True:
        p = Perception(agent.receive())
        cycles += 1
        if p.ball is not None and cycles > 10:
            ball = p.ball
        if p.acc:
            acc = p.acc
        # The first cycles: placed and settled, then the game is started from the monitor port.
        if cycles <= 25:
            agent.send(f"{beam}(syn)" if cycles in (2, 3) else "(syn)")
            if cycles == 25:
                monitor = Connection(args.monitor)
                monitor.send("(playMode PlayOn)")
                monitor.close()
            continue
        for j, name in enumerate(perceptors):
            angles[j] = p.angles.get(name, angles[j])
        targets, commands = engine.tick(p.time, angles, sensor_values(engine.sensors, p, sensors))
        # Velocity commands for every hinge: the engine's PID output where it commands a joint,
        # 0 (hold) elsewhere; degrees/s to rad/s, within SimSpark's motor speed.
        parts = []
        for j, eff in enumerate(effectors):
            w = math.radians(commands[j]) if engine.active[j] else 0.0
            parts.append(f"({eff} {w:.4f})")
        agent.send("".join(parts) + "(syn)")
        if engine.done and ended_at is None:
            ended_at = p.time
        if ended_at is not None and p.time - ended_at >= args.seconds:
            break
    agent.close()

    upright = acc is not None and acc[2] > 7.0
    print(f"ran {pathlib.Path(args.behavior).name} after {pathlib.Path(args.prep).name if args.prep else 'nothing'}: {cycles} cycles")
    print(f"ball seen {ball} m away {args.seconds:g} s after the behavior ended")
    print(f"robot {'upright' if upright else 'fallen'} (accelerometer z {acc[2] if acc else float('nan'):.2f} m/s²)")
    return 0 if ball is not None else 1


if __name__ == "__main__":
    sys.exit(main())
