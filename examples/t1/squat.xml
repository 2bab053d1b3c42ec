<!--
  A squat for the Booster T1: from the standing posture of stand.xml (docs/protocols/
  rcssservermj.md §10.1) the knees bend 30 deg more and the hip and ankle pitch 15 deg more each,
  so the torso goes straight down over the feet; then everything returns to the standing posture.
  It ends where it starts, so it can be repeated back to back (after stand.xml). Down and up take
  one second each: the in-phase squat of amplitude 15 deg at 0.5 Hz that §10.1 measured to stay
  up with the standing gains. Arms, head and waist hold the standing posture.

  T1 signs: knee flexion +, hip flexion -, ankle toe-up - (robots/t1.toml).
-->
<behavior name="T1Squat" type="slot" robot="t1">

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
