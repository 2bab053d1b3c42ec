"""The Python package against the engine it wraps: the API (check, compile, load, Engine, the
errors) and, on every example, the targets and commands of `mdlc trace` bit for bit.

Run by tests/it/embed.rs with the package built from this checkout first on PYTHONPATH, the
project's root in MDLC_ROOT and the mdlc executable in MDLC_EXE."""

import json
import os
import pathlib
import subprocess
import unittest

import numpy as np

import mdlc

ROOT = pathlib.Path(os.environ["MDLC_ROOT"])
EXE = os.environ["MDLC_EXE"]
EXAMPLES = sorted(p for p in (ROOT / "examples").rglob("*") if p.suffix in (".xml", ".step"))
BAD = '<behavior type="slot"><slot delta="400"><move id="8" angle="-400"/></slot></behavior>'
KICK = ROOT / "examples/nao/kick.xml"


def bits(values):
    return np.asarray(values, dtype=np.float64).view(np.int64).tolist()


def trace(path):
    out = subprocess.run([EXE, "trace", str(path), "--format", "json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


class Api(unittest.TestCase):
    def test_check_gives_what_check_format_json_prints(self):
        got = mdlc.check(BAD, name="bad.xml")
        cli = subprocess.run([EXE, "check", "-", "--format", "json"], input=BAD, capture_output=True, text=True)
        want = [json.loads(line) for line in cli.stdout.splitlines()]
        self.assertEqual(len(got), 1)
        self.assertEqual(len(want), 1)
        for key in ("code", "severity", "message", "line", "column", "start", "end", "help"):
            self.assertEqual(getattr(got[0], key), want[0][key], key)
        self.assertEqual(got[0].file, "bad.xml")
        self.assertEqual(mdlc.check(KICK), [])
        self.assertEqual(mdlc.check(pathlib.Path(KICK)), [])

    def test_errors_are_exceptions_carrying_the_diagnostics(self):
        with self.assertRaises(mdlc.CompileError) as e:
            mdlc.compile(BAD)
        self.assertIsInstance(e.exception, mdlc.MdlcError)
        self.assertEqual([d.code for d in e.exception.diagnostics], ["mdl::check::joint_limit"])
        with self.assertRaises(mdlc.LoadError):
            mdlc.load(b"MDLB not really")
        with self.assertRaises(mdlc.RobotError):
            mdlc.compile(KICK, robot="no-such-robot")
        with self.assertRaises(OSError):
            mdlc.compile("no-such-file.xml")
        with self.assertRaises(TypeError):
            mdlc.compile(42)

    def test_parameters_are_given_by_name_and_bytes_round_trip(self):
        kick = mdlc.compile(KICK, params={"kick_kp": 9.0})
        self.assertEqual(kick.params["kick_kp"], 9.0)
        self.assertEqual(kick.robot, "nao")
        self.assertEqual((kick.perceptors[0], kick.effectors[0], len(kick.limits)), ("hj1", "he1", len(kick.joints)))
        again = mdlc.load(kick.to_bytes())
        self.assertEqual(again.to_bytes(), kick.to_bytes())
        self.assertEqual(again.params, kick.params)
        self.assertLess(len(kick.to_bytes(strip=True)), len(kick.to_bytes()))
        with self.assertRaises(mdlc.LoadError):
            mdlc.load(kick.to_bytes(), robot="t1")
        with self.assertRaisesRegex(ValueError, "kick_kq"):
            mdlc.compile(KICK, params={"kick_kq": 1.0})

    def test_the_engine_runs_prep_main_and_restarts(self):
        stand = mdlc.compile(ROOT / "examples/nao/stand.xml")
        kick = mdlc.compile(KICK)
        engine = mdlc.Engine(kick, prep=stand)
        self.assertEqual(engine.joints, kick.joints)
        self.assertEqual(engine.sensors, kick.sensors)
        angles = np.zeros(len(engine.joints))
        ticks = 0
        while not engine.done and ticks < 1000:
            targets, commands = engine.tick(ticks * 0.02, angles)
            # An ideal plant: each joint turns at its command.
            angles = np.where(engine.active, angles + commands * 0.02, angles)
            ticks += 1
        self.assertTrue(engine.done and engine.main_begun)
        self.assertLess(ticks, 1000)
        engine.restart()
        self.assertFalse(engine.done or engine.main_begun)
        with self.assertRaises(ValueError):
            engine.tick(0.0, [0.0] * 3)
        with self.assertRaises(ValueError):
            mdlc.Engine(kick, start="halfway")
        # Any sequence of numbers will do.
        engine.tick(0.0, [0.0] * len(engine.joints), [0.0] * len(engine.sensors))


class Exact(unittest.TestCase):
    def test_every_example_gives_the_targets_of_mdlc_trace_bit_for_bit(self):
        self.assertGreater(len(EXAMPLES), 20)
        for path in EXAMPLES:
            with self.subTest(example=str(path.relative_to(ROOT))):
                want = trace(path)
                behavior = mdlc.compile(path)
                self.assertEqual(behavior.joints, want["joints"])
                engine = mdlc.Engine(behavior)
                t = want["trace"]
                for n, time in enumerate(t["time"]):
                    targets, commands = engine.tick(time, np.array(t["actual"][n]))
                    self.assertEqual(engine.active.tolist(), t["active"][n], f"tick {n}")
                    # As bits: -0.0 and 0.0 differ, a NaN would not equal itself.
                    self.assertEqual(bits(targets), bits(t["target"][n]), f"tick {n}: targets")
                    self.assertEqual(bits(commands), bits(t["command"][n]), f"tick {n}: commands")


if __name__ == "__main__":
    unittest.main()
