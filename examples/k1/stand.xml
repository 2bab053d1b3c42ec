<!--
  Stand for the Booster K1 on rcssservermj. Run: mdlc run examples/k1/stand.xml (the file names
  its robot). From wherever the joints are (the spawn pose has them all at 0, arms stretched
  sideways) to the T1's measured standing posture (docs/protocols/rcssservermj.md §10.1; the K1 has no
  waist) in one second, then hold it for one more.

  K1 signs are the T1's (the server's raw convention, robots/k1.toml): pitch joints turn about
  +y, so hip flexion is negative, knee flexion positive and the ankle's toe-up negative; the arms
  hang down at shoulder roll -77 (left) / +77 (right). The server-side PD gains are the robot
  file's (`pd`), not set here.

  Measured on the real server with those gains (robots/k1.toml): the K1 spawns with its torso
  at 1.00 m, drops onto its feet and settles at 0.542 m within 1 s; it stands for 10 s with a
  tilt of at most 0.6 deg, knees at 23.9 deg for 22.9 (tests/it/run.rs).
-->
<behavior name="K1Stand" type="slot" robot="k1">

    <slot name="posture" delta="1000">
        <move id="HeadYaw" angle="0" />
        <move id="HeadPitch" angle="0" />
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
