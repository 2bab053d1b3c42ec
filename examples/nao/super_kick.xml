<!--
  The super kick with the right leg for the NAO (thesis §7.6, Figures 7.61, 7.62; Table 7.17:
  5.47 m, the robot may fall): "balance the robot forward while pushing the leg back and
  backwards again while kicking". Slot language with sine interpolation; the slots of
  examples/nao/kick.xml (shift, lift, align, kick, retract), with the support leg (LThigh2,
  LAnkle1, LKnee) moved in the lift and in the kick, so that the whole body swings into the ball.

  The thesis gives that sentence, the ball's path and the torso's oscillation; no joint values.
  Reading used: the support leg's hip pitch, ankle pitch and knee are parameters in the lift
  (fwd_hip, fwd_ankle) and in the kick (back_lean_hip, back_ankle, sup_knee), with the kicking
  leg's values, and all were tuned by measuring (a random search, 3 runs each). The values it
  found are not the sentence's literal reading: while the leg is drawn back the support shank is
  tipped back (LAnkle1 +36, LThigh2 -10), and in the kick it is thrown forward (LAnkle1 -2,
  LThigh2 -18, the knee straightening from -30 to -26) while the kicking hip swings through to
  +90: the body falls to the left through the kick and the foot meets the ball with the body's
  speed added. Angles in degrees, server raw convention; delta in milliseconds; kp in rad/s per
  rad.
  Tried and measured (3 runs each): the literal reading on the first kick (support hip +35 and
  ankle +5 while drawing back, hip 0 and ankle +30 in the kick) 2.61 m; the tuned kick's values
  with the support leg left as in the kick, 4.51 m (the robot stays up).

  Measured on the NAO (robots/nao0) on rcssservermj, 10 runs (seeds 1-10), ball 0.24 m ahead;
  the command (an XML comment cannot hold a double dash, so each option below takes two):
    mdlc eval examples/nao/super_kick.xml -metric kick -runs 10 -jobs 1
    ball distance 6.68 +- 0.19 m; the robot falls in 10 of 10 runs, on its side 1.30-1.32 s after
    the start (to its left; it comes to rest face down); torso average oscillation 85.8 deg/s.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="SuperKickRight" type="slot" robot="nao">
    <param name="kick_kp" value="29.85" min="0" max="50" />
    <param name="kick_hip" value="90.25" min="-25" max="100" />
    <param name="kick_knee" value="-12.02" min="-130" max="1" />
    <param name="kick_ms" value="132.29" min="20" max="500" />
    <param name="back_hip" value="5" min="-25" max="100" />
    <param name="back_knee" value="-20" min="-130" max="1" />
    <param name="align_ms" value="100.54" min="20" max="500" />
    <param name="align_hip" value="11.27" min="-25" max="100" />
    <param name="align_knee" value="-75.53" min="-130" max="1" />
    <param name="fwd_hip" value="-10" min="-25" max="100" />
    <param name="fwd_ankle" value="36.22" min="-45" max="75" />
    <param name="back_lean_hip" value="-17.75" min="-25" max="100" />
    <param name="back_ankle" value="-2.1" min="-45" max="75" />
    <param name="sup_knee" value="-25.59" min="-130" max="1" />
    <param name="lean_kp" value="16.03" min="0" max="50" />

    <slot name="shift" delta="400">
        <move id="&LThigh1;" angle="-9" kp="6" />
        <move id="&RThigh1;" angle="-9" kp="6" />
        <move id="&LAnkle2;" angle="9" kp="6" />
        <move id="&RAnkle2;" angle="9" kp="6" />
        <move id="&LThigh2;" angle="15" />
        <move id="&RThigh2;" angle="15" />
        <move id="&LKnee;" angle="-30" />
        <move id="&RKnee;" angle="-30" />
        <move id="&LAnkle1;" angle="15" />
        <move id="&RAnkle1;" angle="15" />
    </slot>

    <slot name="lift" delta="300">
        <move id="&RThigh2;" angle="$back_hip" />
        <move id="&RKnee;" angle="$back_knee" />
        <move id="&RAnkle1;" angle="35" />
        <move id="&LThigh2;" angle="$fwd_hip" kp="$lean_kp" kd="0.1" />
        <move id="&LAnkle1;" angle="$fwd_ankle" kp="$lean_kp" kd="0.1" />
    </slot>

    <slot name="align" delta="$align_ms">
        <move id="&RThigh2;" angle="$align_hip" kp="8" kd="0.2" />
        <move id="&RKnee;" angle="$align_knee" kp="8" kd="0.2" />
        <move id="&RAnkle1;" angle="20" kp="8" />
    </slot>

    <slot name="kick" delta="$kick_ms">
        <move id="&RThigh2;" angle="$kick_hip" phasei="0" phasef="pi/2" kp="$kick_kp" kd="0.2" />
        <move id="&RKnee;" angle="$kick_knee" phasei="0" phasef="pi/2" kp="$kick_kp" kd="0.2" />
        <move id="&RAnkle1;" angle="5" kp="10" />
        <move id="&LThigh2;" angle="$back_lean_hip" kp="$lean_kp" kd="0.1" />
        <move id="&LAnkle1;" angle="$back_ankle" kp="$lean_kp" kd="0.1" />
        <move id="&LKnee;" angle="$sup_knee" kp="$lean_kp" kd="0.1" />
    </slot>

    <slot name="retract" delta="300">
        <move id="&RThigh2;" angle="15" />
        <move id="&RKnee;" angle="-30" />
        <move id="&RAnkle1;" angle="15" />
        <move id="&LThigh2;" angle="15" />
        <move id="&LAnkle1;" angle="15" />
        <move id="&LKnee;" angle="-30" />
    </slot>
</behavior>
