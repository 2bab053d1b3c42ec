<!--
  A forward kick with the right leg for the NAO, in the slot language with sine interpolation
  (thesis §7.6, Figure 7.55; Table 7.17: 2.92 m, the robot stays up): shift the weight onto the
  left (support) leg, lift the right leg back, bring it level with the support leg quickly, kick
  forward, then return and stand. The kick is split into "align" and "kick" as §7.6 advises:
  swinging the leg from back to front in one slot overshoots and scrapes the foot on the ground.

  The thesis gives the phases (Figure 7.55) and the result, no joint values: they were tuned by
  hand. Reading used: the phases as described, every value ours. Angles in degrees, server raw
  convention: + swings a thigh forward (Thigh2), - bends a knee, + lifts the toes (Ankle1). Roll:
  - on both Thigh1 swings the legs to the robot's right, which moves the torso left over the left
  foot; + on both Ankle2 keeps the soles flat. Slot durations (delta) in milliseconds. Gains kp
  (rad/s per rad) and kd (rad/s per rad/s) per move where a slot needs them.

  The parameters are the values that matter (the kick's gain, angles and durations, the draw-back
  and the alignment); they were tuned by measuring (a random search over them, 3 runs each) from
  the hand-made first version (2.74 m): the kick now starts from a leg drawn back less far
  (hip +5, knee -43) and aligned over a longer 220 ms, and kicks stiffer (kp 33.5).

  Measured on the NAO (robots/nao0) on rcssservermj, 10 runs (seeds 1-10), ball 0.24 m ahead;
  the command (an XML comment cannot hold a double dash, so each option below takes two):
    mdlc eval examples/nao/kick.xml -metric kick -runs 10 -jobs 1
    ball distance 4.35 +- 0.03 m, falls 0 of 10 (the robot stays up); torso average
    oscillation 17.9 deg/s.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="KickRight" type="slot" robot="nao">
    <param name="kick_kp" value="33.5" min="0" max="50" />
    <param name="kick_hip" value="57" min="-25" max="100" />
    <param name="kick_knee" value="-1.3" min="-130" max="1" />
    <param name="kick_ms" value="102" min="20" max="500" />
    <param name="back_hip" value="5" min="-25" max="100" />
    <param name="back_knee" value="-43" min="-130" max="1" />
    <param name="align_ms" value="220" min="20" max="500" />
    <param name="align_hip" value="26.6" min="-25" max="100" />
    <param name="align_knee" value="-55" min="-130" max="1" />

    <!-- bend a little and sway over the left foot -->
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

    <!-- lift the right foot and draw the leg back; the left leg holds the body -->
    <slot name="lift" delta="300">
        <move id="&RThigh2;" angle="$back_hip" />
        <move id="&RKnee;" angle="$back_knee" />
        <move id="&RAnkle1;" angle="35" />
        <move id="&LAnkle1;" angle="15" kp="8" kd="0.1" />
    </slot>

    <!-- quickly bring the kicking leg level with the support leg, foot just above the ground -->
    <slot name="align" delta="$align_ms">
        <move id="&RThigh2;" angle="$align_hip" kp="8" kd="0.2" />
        <move id="&RKnee;" angle="$align_knee" kp="8" kd="0.2" />
        <move id="&RAnkle1;" angle="20" kp="8" />
    </slot>

    <!-- straighten the leg forward through the ball: start fast, end at rest -->
    <slot name="kick" delta="$kick_ms">
        <move id="&RThigh2;" angle="$kick_hip" phasei="0" phasef="pi/2" kp="$kick_kp" kd="0.2" />
        <move id="&RKnee;" angle="$kick_knee" phasei="0" phasef="pi/2" kp="$kick_kp" kd="0.2" />
        <move id="&RAnkle1;" angle="5" kp="10" />
    </slot>

    <!-- pull the leg back under the body -->
    <slot name="retract" delta="300">
        <move id="&RThigh2;" angle="15" />
        <move id="&RKnee;" angle="-30" />
        <move id="&RAnkle1;" angle="15" />
    </slot>

    <!-- sway back over both feet -->
    <slot name="recenter" delta="400">
        <move id="&LThigh1;" angle="0" />
        <move id="&RThigh1;" angle="0" />
        <move id="&LAnkle2;" angle="0" />
        <move id="&RAnkle2;" angle="0" />
    </slot>

    <!-- stand up straight -->
    <slot name="stand" delta="400">
        <move id="&LThigh2;" angle="0" />
        <move id="&RThigh2;" angle="0" />
        <move id="&LKnee;" angle="0" />
        <move id="&RKnee;" angle="0" />
        <move id="&LAnkle1;" angle="0" />
        <move id="&RAnkle1;" angle="0" />
    </slot>

</behavior>
