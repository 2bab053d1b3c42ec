<!-- mdlc: allow(may_exceed_limit) -->
<!-- Allowed: the thesis's example as printed: over the declared sensor ranges `30 + |gyro.x|` can ask the ankles for more than their 75 deg; the runtime clamps the target there (below). -->
<!--
  Example1 of the thesis (Appendix C.2): bend the knees, then stretch them again, with sine
  interpolation over 200 ms per slot. The ankles add the absolute gyroscope rate to stabilise.

  Reading: corrected. The thesis bends with LThigh1/RThigh1, which §7 uses as the hip *roll*
  joints (ERRATA.md); a bend needs the hip *pitch* joints, LThigh2/RThigh2, so they are used here.
  Signs are the server's raw convention: + swings a thigh forward, - bends a knee, + lifts the toes.

  Expected: `30 + |gyro.x|` can reach 210 deg over the NAO's declared gyro range (+-180 deg/s),
  beyond the ankles' 75 deg stop, so the checker warns (twice) that the runtime will clamp it.
  The entity names (&LThigh2; ...) are built in for the NAO, so no DTD is needed.

  Measured (mdlc eval examples/nao/example1.xml, metric walk from 0 s, 10 runs of 12 s, on the
  NAO on rcssservermj): it stays up in 10 of 10 (torso oscillation 30.5 ± 0.1 deg/s) and creeps
  forward 0.037 m/s while the gyroscope-driven ankles settle.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="Example1" type="slot" robot="nao">

    <slot name="bend" delta="200">
        <move id="&LThigh2;" angle="30" kd="0.2" />
        <move id="&RThigh2;" angle="30" kd="0.2" />
        <move id="&LKnee;" angle="-60" />
        <move id="&RKnee;" angle="-60" />
        <move id="&LAnkle1;" angle="30 + |gyro.x|" />
        <move id="&RAnkle1;" angle="30 + |gyro.x|" />
    </slot>

    <slot name="stretch" delta="200">
        <move id="&LThigh2;" angle="0" />
        <move id="&RThigh2;" angle="0" />
        <move id="&LKnee;" angle="0" />
        <move id="&RKnee;" angle="0" />
        <move id="&LAnkle1;" angle="0" />
        <move id="&RAnkle1;" angle="0" />
    </slot>

</behavior>
