<!-- expect: nothing -->
<!--
  A forward kick with the right leg for the NAO, in the slot language with sine interpolation
  (thesis §7.6, Figure 7.55): shift the weight onto the left (support) leg, lift the right leg
  back, bring it level with the support leg quickly, kick forward, then return and stand.
  The kick is split into "align" and "kick" as §7.6 advises: swinging the leg from back to front
  in one slot overshoots and scrapes the foot on the ground.

  Angles in degrees, server raw convention: + swings a thigh forward (Thigh2), - bends a knee,
  + lifts the toes (Ankle1). Roll: - on both Thigh1 swings the legs to the robot's right, which
  moves the torso left over the left foot; + on both Ankle2 keeps the soles flat.
  Slot durations (delta) in milliseconds. Gains kp (rad/s per rad) and kd (rad/s per rad/s) are
  given per move where a slot needs them: stiff on the support leg, stiffer still in the kick.
  Authored from the thesis's description; the thesis gives no numbers for its kick.
-->
<behavior name="KickRight" type="slot" robot="nao">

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
        <move id="&RThigh2;" angle="-15" />
        <move id="&RKnee;" angle="-70" />
        <move id="&RAnkle1;" angle="35" />
        <move id="&LAnkle1;" angle="15" kp="8" kd="0.1" />
    </slot>

    <!-- quickly bring the kicking leg level with the support leg, foot just above the ground -->
    <slot name="align" delta="120">
        <move id="&RThigh2;" angle="20" kp="8" kd="0.2" />
        <move id="&RKnee;" angle="-55" kp="8" kd="0.2" />
        <move id="&RAnkle1;" angle="20" kp="8" />
    </slot>

    <!-- straighten the leg forward through the ball: start fast, end at rest -->
    <slot name="kick" delta="100">
        <move id="&RThigh2;" angle="55" phasei="0" phasef="pi/2" kp="12" kd="0.2" />
        <move id="&RKnee;" angle="-5" phasei="0" phasef="pi/2" kp="12" kd="0.2" />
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
