"""mdlc inside your own agent: check, compile and run robot motion behaviors.

The behaviors are mdlc's languages (slot XML, step scripts, Fourier XML, the FCPCodebase slot
dialect, the ODW walk); the engine is the one `mdlc run` drives, ticked by your agent once per
20 ms cycle with the joint angles and sensor values it already has. See docs/embedding.md.

    import mdlc
    kick = mdlc.compile("kick.xml", robot="nao")
    engine = mdlc.Engine(kick)
    while not engine.done:
        targets, commands = engine.tick(time, angles)   # angles in engine.joints order, degrees
        ...send commands[i] (deg/s) for each i where engine.active[i]...
"""

from ._mdlc import (
    Behavior,
    CompileError,
    Diagnostic,
    Engine,
    LoadError,
    MdlcError,
    RobotError,
    check,
    compile,
    load,
    robots,
)

__all__ = [
    "Behavior",
    "CompileError",
    "Diagnostic",
    "Engine",
    "LoadError",
    "MdlcError",
    "RobotError",
    "check",
    "compile",
    "load",
    "robots",
]
