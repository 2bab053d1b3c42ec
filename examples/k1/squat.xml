<!--
  A squat for the Booster K1. Run it after the stand: mdlc run examples/k1/squat.xml with the
  option prep examples/k1/stand.xml (after two dashes, which an XML comment cannot hold). From
  the standing posture of stand.xml the knees bend 30 deg
  more and the hip and ankle pitch 15 deg more each, so the torso goes straight down over the
  feet; then everything returns to the standing posture. It ends where it starts, so it can be
  repeated back to back. Down and up take one second each (as the T1's squat, examples/t1/).
  Arms and head hold the standing posture.

  K1 signs: knee flexion +, hip flexion -, ankle toe-up - (robots/k1.toml).

  Measured on the real server with the robot file's gains: torso 0.542 -> 0.502 -> 0.542 m, the
  knee reaches 55.1 deg for its 52.9 deg target and is never more than 3.4 deg off it, tilt at
  most 1 deg; it stands afterwards (tests/it/run.rs).
-->
<behavior name="K1Squat" type="slot" robot="k1">

    <param name="depth" value="15" min="0" max="20" />

    <slot name="down" delta="1000">
        <move id="LHipPitch" angle="-11.5 - $depth" />
        <move id="RHipPitch" angle="-11.5 - $depth" />
        <move id="LKnee" angle="22.9 + 2 * $depth" />
        <move id="RKnee" angle="22.9 + 2 * $depth" />
        <move id="LAnklePitch" angle="-11.5 - $depth" />
        <move id="RAnklePitch" angle="-11.5 - $depth" />
        <move id="LShoulderRoll" angle="-77" />
        <move id="RShoulderRoll" angle="77" />
    </slot>

    <slot name="up" delta="1000">
        <move id="LHipPitch" angle="-11.5" />
        <move id="RHipPitch" angle="-11.5" />
        <move id="LKnee" angle="22.9" />
        <move id="RKnee" angle="22.9" />
        <move id="LAnklePitch" angle="-11.5" />
        <move id="RAnklePitch" angle="-11.5" />
        <move id="LShoulderRoll" angle="-77" />
        <move id="RShoulderRoll" angle="77" />
    </slot>

</behavior>
