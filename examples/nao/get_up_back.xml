<!--
  Get up after falling backwards, for the NAO (thesis §7.8, Figures 7.72-7.75; Table 7.18:
  7.4 s, 10 key poses; the issue's target 3.2 s; the best of 2008, SEU's, 2.0 s). Slot language
  with sine interpolation, one key pose per slot, every joint under the agent's PD.

  The thesis names two approaches, turning over onto the front and then using the get-up from
  the front, or a gait that gets up directly; it used the first at the beginning and then the
  second, and prints no joint values for either. Reading used: the first approach, every value
  ours and measured. FCP's direct Get_Up_Back never stands on this model (0 of 10), and neither
  did direct sit-ups of our own (below), so this file turns the robot over to its left first:
  1. prop: the right arm goes down beside the hip and turns its elbow outward (RShoulder1 -120,
     RUpperArm -90), the left arm goes overhead out of the way (LShoulder1 +120), the left leg
     lifts forward (LThigh2 +90);
  2. side: the right forearm bends into the ground (RElbow +90) and the head turns left: the
     right side of the body is pushed up and the robot rolls onto its left side, where the
     lifted left leg holds it;
  3. over: the right leg swings forward (RThigh2 +90) and the right arm comes to the front,
     which moves the weight ahead of the left side;
  4. front: the left leg drops (LThigh2 0) and the right hip yaw-pitch opens (RHip -50): the
     robot tips onto its front;
  5. flat: legs, head and right arm back to 0, the left arm kept overhead, so it lies face down;
  6-9. the key poses of examples/nao/get_up_front.xml (tuck, frog, sit, stand), re-tuned here
     (the arms' swing -72, not -117, and they end at -23; the legs spread 34, not 40).
  Angles in degrees, server raw convention; delta in milliseconds; kp in rad/s per rad (39 for
  the roll, 13.5 for the get-up). The values were tuned by measuring (random searches of 5-10
  runs each) from the first working version, which stood in 3.53 s in 8 of 10 runs; a faster
  two stood in 3.10 s but in only 26 and 27 of 30 runs (seeds 1-30; 8 of 10 in the worst ten),
  one in 3.42 s in 37 of 40.
  This one is 0.45 s slower than those and stood up in all but one of its 30 runs.
  Tried and measured: FCP-like direct sit-ups (legs up, then down with the arms swinging from
  overhead to the feet, then a frog squat) tipped the robot back over its head or left it
  lying (torso at most 0.15 m in our first versions; a random search over 33 parameters reached
  0.37 m but never stood); a backward roll over the head (tuck, then legs and arms overhead)
  stayed on the back; rolling by the legs' hip rolls (Thigh1, which on the back only scissor the
  legs in the ground plane) or the right arm's Shoulder2 alone stayed on the back (the chest
  turned at most 14 degrees); the roll without the left arm overhead in the "flat" pose rolled
  back onto the back (0 of 3).

  Measured on the NAO (robots/nao0) on rcssservermj, placed face up, 10 runs; the command (an
  XML comment cannot hold a double dash, so each option below takes two):
    mdlc eval examples/nao/get_up_back.xml -metric getup -start face-up -runs 10 -jobs 1
    time to stand 3.55 +- 0.01 s, stands in 10 of 10, falls 0 of 10 (seeds 11-20: 3.55 +- 0.01 s,
    10 of 10; seeds 21-30: 3.56 +- 0.01 s, 9 of 10). The thesis's 7.4 s is beaten; the issue's
    3.2 s is not (the fastest versions measured, above, stood in 3.10 s in 26-27 of 30 runs).
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="GetUpBack" type="slot" robot="nao">
    <param name="kp" value="13.5" min="0" max="50" />
    <param name="tuck_ms" value="266.1" min="20" max="2000" />
    <param name="frog_ms" value="279.7" min="20" max="2000" />
    <param name="sit_ms" value="361" min="20" max="2000" />
    <param name="stand_ms" value="732.7" min="20" max="3000" />
    <param name="yaw" value="-60.4" min="-90" max="1" />
    <param name="spread" value="34.3" min="0" max="45" />
    <param name="swing" value="-72.1" min="-120" max="120" />
    <param name="end_arm" value="-23.2" min="-120" max="120" />
    <param name="rkp" value="39.3" min="0" max="50" />
    <param name="a_ms" value="400" min="20" max="2000" />
    <param name="b_ms" value="446.8" min="20" max="2000" />
    <param name="c_ms" value="484.6" min="20" max="2000" />
    <param name="d_ms" value="400" min="20" max="2000" />
    <param name="flat_ms" value="872.2" min="20" max="2000" />
    <param name="flat_ls1" value="120" min="-120" max="120" />
    <param name="flat_rs1" value="9.6" min="-120" max="120" />
    <param name="d_yaw" value="-50.1" min="-90" max="1" />
    <slot name="prop" delta="$a_ms">
        <move id="&RShoulder1;" angle="-120" kp="$rkp" />
        <move id="&RUpperArm;" angle="-90" kp="$rkp" />
        <move id="&LShoulder1;" angle="120" kp="$rkp" />
        <move id="&LThigh2;" angle="90" kp="$rkp" />
        <move id="&RThigh2;" angle="0" kp="$rkp" />
        <move id="&RShoulder2;" angle="0" kp="$rkp" />
    </slot>
    <slot name="side" delta="$b_ms">
        <move id="&RElbow;" angle="90" kp="$rkp" />
        <move id="&Head1;" angle="90" kp="$rkp" />
    </slot>
    <slot name="over" delta="$c_ms">
        <move id="&RThigh2;" angle="90" kp="$rkp" />
        <move id="&RElbow;" angle="0" kp="$rkp" />
        <move id="&RShoulder1;" angle="0" kp="$rkp" />
        <move id="&RUpperArm;" angle="0" kp="$rkp" />
        <move id="&LThigh2;" angle="90" kp="$rkp" />
        <move id="&LShoulder1;" angle="120" kp="$rkp" />
    </slot>
    <slot name="front" delta="$d_ms">
        <move id="&LThigh2;" angle="0" kp="$rkp" />
        <move id="&RHip;" angle="$d_yaw" kp="$rkp" />
        <move id="&LHip;" angle="0" kp="$rkp" />
        <move id="&RThigh2;" angle="90" kp="$rkp" />
    </slot>
    <slot name="flat" delta="$flat_ms">
        <move id="&LThigh2;" angle="0" kp="$rkp" />
        <move id="&RThigh2;" angle="0" kp="$rkp" />
        <move id="&RHip;" angle="0" kp="$rkp" />
        <move id="&LShoulder1;" angle="$flat_ls1" kp="$rkp" />
        <move id="&RShoulder1;" angle="$flat_rs1" kp="$rkp" />
        <move id="&Head1;" angle="0" kp="$rkp" />
    </slot>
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
