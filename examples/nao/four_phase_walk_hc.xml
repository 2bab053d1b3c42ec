<!-- mdlc: repeat(forever) -->
<!--
  Four-phase forward walk (thesis §7.1) with the parameters the hill climbing found (Table 7.4;
  §7.1.3, settings of Table 7.3): four_phase_walk.xml, where the walk, its reading of Figure 7.4
  and its units are described, with these values in place of Table 7.1's (tests/it/library.rs
  checks that nothing else differs).
  Measured (mdlc eval examples/nao/four_phase_walk_hc.xml, metric walk, 10 runs, on the NAO on rcssservermj,
  docs/eval.md), at the default kp 6: 0.033 ± 0.001 m/s forward, 0 falls in 10 (the thesis: 0.2281 m/s,
  Table 7.14).
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="FourPhaseWalkHc" type="slot" robot="nao">
    <param name="kp" value="6" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <param name="A" value="47.62" min="37" max="57" />
    <param name="B" value="42.67" min="33" max="53" />
    <param name="C" value="-82.61" min="-93" max="-73" />
    <param name="D" value="-87.41" min="-97" max="-77" />
    <param name="E" value="47.26" min="37" max="57" />
    <param name="F" value="54.69" min="45" max="65" />
    <param name="G" value="50.05" min="40" max="60" />
    <param name="d1" value="20.00" min="20" max="100" />
    <param name="d2" value="20.00" min="20" max="100" />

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
