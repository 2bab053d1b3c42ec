<!-- mdlc: repeat(forever) -->
<!--
  Four-phase forward walk (thesis §7.1, Figures 7.2-7.4) in the slot language with sine
  interpolation: four key poses, one slot each, repeated until stopped: raise the left leg (RL),
  land it (LL), raise the right leg (RR), land it (LR). Parameters A-G and the slot durations
  d1, d2 (ms) of Table 7.1, the manual definition; ranges of Table 7.2. The hill-climbing and
  genetic-algorithm sets (Tables 7.4 and 7.6) are four_phase_walk_hc.xml and
  four_phase_walk_ga.xml: this file with other values (a test keeps them so).

  Reading: the thesis draws which of the seven angles goes to which joint in which slot only in
  Figure 7.4, which the text does not carry. Used here, from the values' sizes and §7.1's
  description (the knees stay bent so the torso keeps its height; the swing foot lands slightly
  in front): the swing leg's thigh pitch is A, the support leg's B; the swing knee is D (more
  bent) while raised and C when landed, the support knee C; the swing ankle pitch is F while
  raised and G when landed, the support ankle E. The raise slots last d1, the land slots d2.
  Only the pitch joints move (Thigh2, Knee, Ankle1), as in the thesis. The right leg's slots are
  the left leg's with the legs swapped (the thesis's half-period symmetry).
  Angles in degrees, server raw convention: + swings a thigh forward, - bends a knee, + lifts the
  toes. A 20 ms slot is one cycle: the PID sees a step, as §7.1.2 notes.
  Measured (mdlc eval examples/nao/four_phase_walk.xml, metric walk, 10 runs, on the NAO on rcssservermj,
  docs/eval.md), at the default kp 6: 0.026 ± 0.000 m/s forward, 0 falls in 10 (the thesis: 0.1600 m/s,
  Table 7.14).
  The three sets keep the thesis's order (manual < hill climbing < GA) but are far slower than
  it measured: the reading of Figure 7.4 above is ours, and the 20 ms slots (one cycle) are steps
  the PID cannot follow. With the GA set, kp 5 gave 0.095 and kp 7 or more did not walk (2 runs
  each). `mdlc optimize` (docs/optimize.md) is the thesis's own remedy, §7.1.3.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="FourPhaseWalk" type="slot" robot="nao">
    <param name="kp" value="6" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <param name="A" value="47.0" min="37" max="57" />
    <param name="B" value="43.0" min="33" max="53" />
    <param name="C" value="-83.0" min="-93" max="-73" />
    <param name="D" value="-87.0" min="-97" max="-77" />
    <param name="E" value="47.0" min="37" max="57" />
    <param name="F" value="55.0" min="45" max="65" />
    <param name="G" value="50.0" min="40" max="60" />
    <param name="d1" value="20" min="20" max="100" />
    <param name="d2" value="20" min="20" max="100" />

    <slot name="RL" delta="$d1">
        <move id="&LThigh2;" angle="$A" kp="$kp" kd="$kd" />
        <move id="&LKnee;" angle="$D" kp="$kp" kd="$kd" />
        <move id="&LAnkle1;" angle="$F" kp="$kp" kd="$kd" />
        <move id="&RThigh2;" angle="$B" kp="$kp" kd="$kd" />
        <move id="&RKnee;" angle="$C" kp="$kp" kd="$kd" />
        <move id="&RAnkle1;" angle="$E" kp="$kp" kd="$kd" />
    </slot>
    <slot name="LL" delta="$d2">
        <move id="&LThigh2;" angle="$A" kp="$kp" kd="$kd" />
        <move id="&LKnee;" angle="$C" kp="$kp" kd="$kd" />
        <move id="&LAnkle1;" angle="$G" kp="$kp" kd="$kd" />
        <move id="&RThigh2;" angle="$B" kp="$kp" kd="$kd" />
        <move id="&RKnee;" angle="$C" kp="$kp" kd="$kd" />
        <move id="&RAnkle1;" angle="$E" kp="$kp" kd="$kd" />
    </slot>
    <slot name="RR" delta="$d1">
        <move id="&RThigh2;" angle="$A" kp="$kp" kd="$kd" />
        <move id="&RKnee;" angle="$D" kp="$kp" kd="$kd" />
        <move id="&RAnkle1;" angle="$F" kp="$kp" kd="$kd" />
        <move id="&LThigh2;" angle="$B" kp="$kp" kd="$kd" />
        <move id="&LKnee;" angle="$C" kp="$kp" kd="$kd" />
        <move id="&LAnkle1;" angle="$E" kp="$kp" kd="$kd" />
    </slot>
    <slot name="LR" delta="$d2">
        <move id="&RThigh2;" angle="$A" kp="$kp" kd="$kd" />
        <move id="&RKnee;" angle="$C" kp="$kp" kd="$kd" />
        <move id="&RAnkle1;" angle="$G" kp="$kp" kd="$kd" />
        <move id="&LThigh2;" angle="$B" kp="$kp" kd="$kd" />
        <move id="&LKnee;" angle="$C" kp="$kp" kd="$kd" />
        <move id="&LAnkle1;" angle="$E" kp="$kp" kd="$kd" />
    </slot>
</behavior>
