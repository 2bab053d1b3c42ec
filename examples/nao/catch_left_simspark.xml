<!--
  catch_left.xml's catch tuned on SimSpark (rcssserver3d 0.7.3), the server it is for;
  catch_left.xml is the model's (docs/behaviors.md says which file is for which server).
  Parameters found by mdlc optimize for examples/nao/catch_left.xml.
  The command: mdlc optimize examples/nao/catch_left.xml, metric catch, goal min, algorithm
  cmaes, sigma 0.15, server simspark, runs 2, jobs 2, seed 1, time 8m, from catch_left.xml's
  values (0.624 s on SimSpark): 296 evaluations in 8 minutes on the 2-core machine, the slower of
  2 runs 0.66 s after 1 evaluation, 0.60 after 3, 0.58 after 11, 0.54 after 168 (the best).
  Then mdlc eval examples/nao/catch_left_simspark.xml, metric catch, server simspark, 10 runs:
  0.564 +- 0.031 s to fall, on the side 10 of 10 (the left: the torso ends 0.30 m to the left of
  where it stood), Table 7.19: 0.60 s. On the model (rcssservermj), 10 runs: 0.45 +- 0.01 s,
  10 of 10 fall. The comments below are catch_left.xml's, about its own values.
  Objective: catch (time to fall, s), minimised, worst of 2 runs per candidate (fall penalty 0).
  Algorithm: CMA-ES (cmaes: initial step 0.15 of every range), seed 1, budget none, 296 evaluations made.
  Measured on simspark: score 0.5400000000000001 at evaluation 168 (run seed 846648912): catch 0.5400 s worst, 2 falls.
  Searched: near_roll in [-25, 45], far_roll in [-45, 25], near_ankle in [-45, 25], far_ankle in [-25, 45], arms in [0, 120], delta in [20, 1000], kp in [0, 50].
-->
<!--
  Catch the ball to the left for the NAO (thesis §7.7, Figures 7.63-7.66; Table 7.17: time to
  fall 0.6 s): the goalkeeper falls on purpose to its left side. Slot language, sine
  interpolation, one fast slot moving LThigh1, RThigh1, LAnkle2 and RAnkle2, with both arms
  raised to cover more of the goal. Its mirror, the catch to the right, is made by
  `mdlc mirror` from this file.

  The thesis gives the joints, the single slot and the result; no angles, gains or duration.
  Reading used (every value ours, measured): both hip rolls swing the legs inward, the left one
  to its stop (LThigh1 -25, the left leg towards the right) and the right one to the left
  (RThigh1 +25), and both ankle rolls press the feet's right edges down (LAnkle2 +25, RAnkle2
  +45, each to its stop): the feet are pulled in under the body and the legs lean left, so the
  robot tips over its left foot (the parameters name the legs by side: near, the one it falls
  towards, here the left; far, the other). The arms swing up (Shoulder1 +90, pointing up).
  Angles in degrees, server raw convention; delta in milliseconds; kp in rad/s per rad.
  Tried and measured (3 runs each): the weight shift of the kick, both legs to the robot's right
  (LThigh1 -25, RThigh1 -45, Ankle2 +25 / +45), balances on the left foot and falls only after
  1.22 s; the slot at 40 ms falls at 0.56 s, at 250 ms 0.54 s, at 300 ms 0.59 s; 200 ms is the
  fastest. The arms raised or not change the time by less than 0.05 s.

  Measured on the NAO (robots/nao0) on rcssservermj, 10 runs (seeds 1-10); the command (an XML
  comment cannot hold a double dash, so each option below takes two):
    mdlc eval examples/nao/catch_left.xml -metric catch -runs 10 -jobs 1
    time to fall 0.39 +- 0.02 s, 10 of 10 fall, on the left side (the torso's up axis ends 0.90
    to the left and 0.40 forward of the start heading). Its mirror falls to the right in
    0.39-0.40 +- 0.03 s (10 of 10, two measurements).
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="CatchLeft" type="slot" robot="nao">
    <param name="near_roll" value="-22.691983167467193" min="-25" max="45" />
    <param name="far_roll" value="6.140357153178414" min="-45" max="25" />
    <param name="near_ankle" value="25" min="-45" max="25" />
    <param name="far_ankle" value="38.03298473588763" min="-25" max="45" />
    <param name="arms" value="112.85795059695931" min="0" max="120" />
    <param name="delta" value="141.53589885295645" min="20" max="1000" />
    <param name="kp" value="39.18861739102857" min="0" max="50" />
    <slot name="shift" delta="$delta">
        <move id="&LThigh1;" angle="$near_roll" kp="$kp" />
        <move id="&RThigh1;" angle="$far_roll" kp="$kp" />
        <move id="&LAnkle2;" angle="$near_ankle" kp="$kp" />
        <move id="&RAnkle2;" angle="$far_ankle" kp="$kp" />
        <move id="&LShoulder1;" angle="$arms" kp="$kp" />
        <move id="&RShoulder1;" angle="$arms" kp="$kp" />
    </slot>
</behavior>
