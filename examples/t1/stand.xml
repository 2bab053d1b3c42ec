<!--
  Stand for the Booster T1 on rcssservermj: from wherever the joints are (the spawn pose has them
  all at 0, arms stretched sideways) to the measured standing posture of
  docs/protocols/rcssservermj.md §10.1 in one second, then hold it for one more.

  T1 signs (the server's raw convention, robots/t1.toml): pitch joints turn about +y, so hip
  flexion is negative, knee flexion positive and the ankle's toe-up negative; the arms hang down
  at shoulder roll -77 (left) / +77 (right). The legs bend so that the knee is twice the hip and
  ankle angle: the torso stays upright over the feet. The server-side PD gains are the robot
  file's (`pd`), not set here.
-->
<behavior name="T1Stand" type="slot" robot="t1">

    <slot name="posture" delta="1000">
        <move id="HeadYaw" angle="0" />
        <move id="HeadPitch" angle="0" />
        <move id="Waist" angle="0" />
        <move id="LShoulderPitch" angle="11.5" />
        <move id="RShoulderPitch" angle="11.5" />
        <move id="LShoulderRoll" angle="-77" />
        <move id="RShoulderRoll" angle="77" />
        <move id="LElbowPitch" angle="0" />
        <move id="RElbowPitch" angle="0" />
        <move id="LElbowYaw" angle="-28.6" />
        <move id="RElbowYaw" angle="28.6" />
        <move id="LHipPitch" angle="-11.5" />
        <move id="RHipPitch" angle="-11.5" />
        <move id="LHipRoll" angle="0" />
        <move id="RHipRoll" angle="0" />
        <move id="LHipYaw" angle="0" />
        <move id="RHipYaw" angle="0" />
        <move id="LKnee" angle="22.9" />
        <move id="RKnee" angle="22.9" />
        <move id="LAnklePitch" angle="-11.5" />
        <move id="RAnklePitch" angle="-11.5" />
        <move id="LAnkleRoll" angle="0" />
        <move id="RAnkleRoll" angle="0" />
    </slot>

    <slot name="hold" delta="1000" />

</behavior>
