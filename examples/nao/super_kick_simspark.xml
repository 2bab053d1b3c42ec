<!--
  super_kick.xml's super kick tuned on SimSpark (rcssserver3d 0.7.3, its 0.042 m ball), the
  server it is for; super_kick.xml is the model's (docs/behaviors.md says which file is for which
  server). Parameters found by mdlc optimize for examples/nao/super_kick.xml.
  The command: mdlc optimize examples/nao/super_kick.xml, metric kick, algorithm cmaes, sigma
  0.15, server simspark, runs 2, jobs 2, seed 1, time 30m, fall penalty 0 (the thesis's super kick
  may fall), from super_kick.xml's values (2.38 m on SimSpark): 1048 evaluations in 30 minutes on
  the 2-core machine; the best of the shorter of 2 runs 2.38 m after 1 evaluation, 3.10 after 20,
  3.91 after 82, 4.58 after 295, 5.37 after 719, 5.60 after 834, 6.02 after 876 (the best).
  Then mdlc eval examples/nao/super_kick_simspark.xml, metric kick, server simspark, 10 runs: the
  ball travels 6.073 +- 0.033 m, and the robot falls on its back in 10 of 10 (Table 7.19: 5.47 m;
  SEU 2008: 6.0 m). On the model (rcssservermj, its 0.11 m ball), 10 runs: 7.43 +- 0.17 m, 10 of
  10 fall. The comments below are super_kick.xml's, about its own values.
  Objective: kick (ball distance, m), maximised, worst of 2 runs per candidate (fall penalty 0).
  Algorithm: CMA-ES (cmaes: initial step 0.15 of every range), seed 1, budget none, 1048 evaluations made.
  Measured on simspark: score -6.021035403807555 at evaluation 876 (run seed 376091929): kick 6.0210 m worst, 2 falls.
  Searched: kick_kp in [0, 50], kick_hip in [-25, 100], kick_knee in [-130, 1], kick_ms in [20, 500], back_hip in [-25, 100], back_knee in [-130, 1], align_ms in [20, 500], align_hip in [-25, 100], align_knee in [-130, 1], fwd_hip in [-25, 100], fwd_ankle in [-45, 75], back_lean_hip in [-25, 100], back_ankle in [-45, 75], sup_knee in [-130, 1], lean_kp in [0, 50].
-->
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
    <param name="kick_kp" value="40.462857093172225" min="0" max="50" />
    <param name="kick_hip" value="89.65981913194531" min="-25" max="100" />
    <param name="kick_knee" value="-18.716151282100157" min="-130" max="1" />
    <param name="kick_ms" value="141.250233425954" min="20" max="500" />
    <param name="back_hip" value="-12.552961343545984" min="-25" max="100" />
    <param name="back_knee" value="-11.389350499722141" min="-130" max="1" />
    <param name="align_ms" value="228.3484567207876" min="20" max="500" />
    <param name="align_hip" value="6.492217714800695" min="-25" max="100" />
    <param name="align_knee" value="-95.16111556247745" min="-130" max="1" />
    <param name="fwd_hip" value="1.1706330668966416" min="-25" max="100" />
    <param name="fwd_ankle" value="12.727169848871092" min="-45" max="75" />
    <param name="back_lean_hip" value="-25" min="-25" max="100" />
    <param name="back_ankle" value="-23.609228031583" min="-45" max="75" />
    <param name="sup_knee" value="-119.44067941482425" min="-130" max="1" />
    <param name="lean_kp" value="27.17840070102981" min="0" max="50" />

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
