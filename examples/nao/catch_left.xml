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
    <param name="near_roll" value="-25" min="-25" max="45" />
    <param name="far_roll" value="25" min="-45" max="25" />
    <param name="near_ankle" value="25" min="-45" max="25" />
    <param name="far_ankle" value="45" min="-25" max="45" />
    <param name="arms" value="90" min="0" max="120" />
    <param name="delta" value="200" min="20" max="1000" />
    <param name="kp" value="50" min="0" max="50" />
    <slot name="shift" delta="$delta">
        <move id="&LThigh1;" angle="$near_roll" kp="$kp" />
        <move id="&RThigh1;" angle="$far_roll" kp="$kp" />
        <move id="&LAnkle2;" angle="$near_ankle" kp="$kp" />
        <move id="&RAnkle2;" angle="$far_ankle" kp="$kp" />
        <move id="&LShoulder1;" angle="$arms" kp="$kp" />
        <move id="&RShoulder1;" angle="$arms" kp="$kp" />
    </slot>
</behavior>
