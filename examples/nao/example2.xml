<!--
  Example2 of the thesis (Appendix C.3): partial Fourier series for the hip pitch and the knees,
  period 0.4 s.

  Reading: corrected (ERRATA.md).
  - The thesis's XML defines LThigh2 twice; the second block is the right hip, RThigh2.
  - The printed right-leg equations put a leading minus and a +pi on the same term, which cancel
    (both legs would move alike). Here the right leg is the left leg delayed by half a period:
    the same amplitude with phase +pi.
  - The knees' second harmonic is printed as sin(4*pi/0.4) without t; it is read as
    -1 * sin(4*pi/0.4 * t), i.e. a term of period 0.2 s, as the thesis's own XML has it.

  Measured (mdlc eval examples/nao/example2.xml, metric walk from 0 s, 10 runs, on the NAO on
  rcssservermj): it falls on its back at 0.78 s in 10 of 10. The thesis gives this file as an
  example of the language, not as a behavior: it bends the hips forward 30 deg and the knees
  50 deg but leaves the ankles at 0, so the body's weight ends behind the feet.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="Example2" type="fourier" robot="nao">

    <fourier joint="&LThigh2;" kd="0.2">
        <sine amplitude="6" period="0.4" phase="0" offset="30" />
    </fourier>

    <fourier joint="&RThigh2;" kd="0.2">
        <sine amplitude="6" period="0.4" phase="pi" offset="30" />
    </fourier>

    <fourier joint="&LKnee;">
        <sine amplitude="-9.6" period="0.4" phase="0" offset="-50" />
        <sine amplitude="-1" period="0.2" />
    </fourier>

    <fourier joint="&RKnee;">
        <sine amplitude="-9.6" period="0.4" phase="pi" offset="-50" />
        <sine amplitude="-1" period="0.2" />
    </fourier>

</behavior>
