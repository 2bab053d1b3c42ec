<!--
  get_up_front.xml for SimSpark (rcssserver3d 0.7.3), the server it is for; get_up_front.xml is
  the model's (docs/behaviors.md says which file is for which server). The same key poses with
  the PD's gain kp 30 instead of 15: on SimSpark, at kp 15 the poses lag their slots and the
  robot never stands (0 of 10); measured, 2 to 6 runs each, laid face down: kp 25 stood 2 of 6,
  30 6 of 6, 35 and 40 2 of 6, 50 0 of 2.
  Then mdlc eval examples/nao/get_up_front_simspark.xml, metric getup, server simspark, 10 runs:
  time to stand 0.97 +- 0.01 s, stands in 10 of 10, falls 0 of 10 in the 15 s runs (Table 7.19:
  3.2 s; SEU 2008: 2.0 s). On the model (rcssservermj) it never stands (0 of 10). The comments
  below are get_up_front.xml's, about kp 15.
-->
<!--
  Get up after falling forward, for the NAO (thesis §7.8, Figures 7.68-7.71; Table 7.18: 3.2 s,
  8 key poses; the best of 2008, SEU's, 2.0 s). Slot language with sine interpolation, one key
  pose per slot, every joint under the agent's PD.

  The thesis gives the number of poses (eight), the screenshot of Figure 7.71 and the time; no
  joint values. Reading used: four key poses of our own, learnt from the shape of FCP's
  Get_Up_Front (tests/data/fcpcodebase, not its values or timing), every value measured:
  1. tuck: from lying on the face, hips and knees folded to their stops (Thigh2 100, Knee -130,
     Ankle1 75), the arms a little towards the head (Shoulder1 +25), so the knees come under the
     belly;
  2. frog: the hip yaw-pitch joints open (LHip, RHip -60) and the legs spread (Thigh1 +-40), the
     soles turned flat under the body (Ankle1 40, Ankle2 -+35): the feet land wide beside the
     knees and the body sits back over them;
  3. sit: a deep squat (Thigh2 37, Knee -102, Ankle1 65) while both arms swing down and back to
     -117, which throws the torso upright over the feet;
  4. stand: straighten slowly (1 s), the arms back to the front.
  Angles in degrees, server raw convention; delta in milliseconds; kp in rad/s per rad (15, far
  stiffer than the walk's 3: the poses must be reached within their slots).
  Tried and measured: tucking with the arms straight into the ground, then pushing with them
  (Shoulder1 -90, or +60 / +110) tipped the robot over onto its head or let it lie back down,
  and it never stood (torso at most 0.233 m); with the frog but a 600 ms stand ending with the
  arms down (-90), it stood in 0.97 s but fell on its back after standing in 2 of 5 runs.

  Measured on the NAO (robots/nao0) on rcssservermj, placed face down, 10 runs; the command (an
  XML comment cannot hold a double dash, so each option below takes two):
    mdlc eval examples/nao/get_up_front.xml -metric getup -start face-down -runs 10 -jobs 1
    time to stand 0.95 +- 0.02 s, stands in 10 of 10, falls 0 of 10 (seeds 11-20: 0.93 +- 0.03
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="GetUpFront" type="slot" robot="nao">
    <param name="kp" value="30" min="0" max="50" />
    <param name="tuck_ms" value="250" min="20" max="2000" />
    <param name="frog_ms" value="300" min="20" max="2000" />
    <param name="sit_ms" value="400" min="20" max="2000" />
    <param name="stand_ms" value="1000" min="20" max="3000" />
    <param name="yaw" value="-60" min="-90" max="1" />
    <param name="spread" value="40" min="0" max="45" />
    <param name="swing" value="-117" min="-120" max="120" />
    <param name="end_arm" value="0" min="-120" max="120" />
    <slot name="tuck" delta="$tuck_ms">
        <move id="&LThigh2;" angle="100" kp="$kp" />
        <move id="&RThigh2;" angle="100" kp="$kp" />
        <move id="&LKnee;" angle="-130" kp="$kp" />
        <move id="&RKnee;" angle="-130" kp="$kp" />
        <move id="&LAnkle1;" angle="75" kp="$kp" />
        <move id="&RAnkle1;" angle="75" kp="$kp" />
        <move id="&LShoulder1;" angle="25" kp="$kp" />
        <move id="&RShoulder1;" angle="25" kp="$kp" />
    </slot>
    <slot name="frog" delta="$frog_ms">
        <move id="&LHip;" angle="$yaw" kp="$kp" />
        <move id="&RHip;" angle="$yaw" kp="$kp" />
        <move id="&LThigh1;" angle="$spread" kp="$kp" />
        <move id="&RThigh1;" angle="-$spread" kp="$kp" />
        <move id="&LAnkle1;" angle="40" kp="$kp" />
        <move id="&RAnkle1;" angle="40" kp="$kp" />
        <move id="&LAnkle2;" angle="-35" kp="$kp" />
        <move id="&RAnkle2;" angle="35" kp="$kp" />
        <move id="&LShoulder1;" angle="-15" kp="$kp" />
        <move id="&RShoulder1;" angle="-15" kp="$kp" />
    </slot>
    <slot name="sit" delta="$sit_ms">
        <move id="&LHip;" angle="0" kp="$kp" />
        <move id="&RHip;" angle="0" kp="$kp" />
        <move id="&LThigh1;" angle="7" kp="$kp" />
        <move id="&RThigh1;" angle="-7" kp="$kp" />
        <move id="&LThigh2;" angle="37" kp="$kp" />
        <move id="&RThigh2;" angle="37" kp="$kp" />
        <move id="&LKnee;" angle="-102" kp="$kp" />
        <move id="&RKnee;" angle="-102" kp="$kp" />
        <move id="&LAnkle1;" angle="65" kp="$kp" />
        <move id="&RAnkle1;" angle="65" kp="$kp" />
        <move id="&LAnkle2;" angle="8" kp="$kp" />
        <move id="&RAnkle2;" angle="-8" kp="$kp" />
        <move id="&LShoulder1;" angle="$swing" kp="$kp" />
        <move id="&RShoulder1;" angle="$swing" kp="$kp" />
    </slot>
    <slot name="stand" delta="$stand_ms">
        <move id="&LThigh1;" angle="0" kp="$kp" />
        <move id="&RThigh1;" angle="0" kp="$kp" />
        <move id="&LThigh2;" angle="0" kp="$kp" />
        <move id="&RThigh2;" angle="0" kp="$kp" />
        <move id="&LKnee;" angle="0" kp="$kp" />
        <move id="&RKnee;" angle="0" kp="$kp" />
        <move id="&LAnkle1;" angle="0" kp="$kp" />
        <move id="&RAnkle1;" angle="0" kp="$kp" />
        <move id="&LAnkle2;" angle="0" kp="$kp" />
        <move id="&RAnkle2;" angle="0" kp="$kp" />
        <move id="&LShoulder1;" angle="$end_arm" kp="$kp" />
        <move id="&RShoulder1;" angle="$end_arm" kp="$kp" />
    </slot>
</behavior>
