<!--
  Side walk to the left (thesis §7.4, eq. 7.15-7.24, parameters of Table 7.12) as a partial
  Fourier series. side_walk_right.xml is this file mirrored (`mdlc mirror`), not a copy.

  Reading: corrected (docs/thesis-errata.md), in the server's raw sign convention: one leg is the
  other delayed by half a period (+pi), every joint, pitch and roll, without the printed
  equations' leading minus (which cancels the +pi, so that as printed both legs do the same thing
  and no foot lifts). For the roll joints (Thigh1, Ankle2) this is the opposite sign of the
  printed eq. 7.16 and 7.24 read in the raw convention: the legs open and close (both abduct, in
  the FCP convention's terms) instead of swaying together. With the printed roll signs the robot
  steps in place (0.000 m/s, as on SimSpark); with these it walks sideways.
  Which leg lags decides the direction; the thesis does not say. Here the left leg lags, and the
  robot walks to its left. The gait starts smoothly from the zero pose; no preparation is needed.
  Measured (mdlc eval examples/nao/side_walk_left.xml, metric side, 10 runs, on the NAO on
  rcssservermj, docs/eval.md): 0.167 ± 0.002 m/s to the left, 0 falls in 10, at the default kp 12
  (the thesis: 0.114, Table 7.15); 0.140 ± 0.002 at kp 10; at kp 15 it falls on its back in
  1.2 s, 10 of 10.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="SideWalkLeft" type="fourier" robot="nao">
    <!-- The PID gains (eq. 5.8: rad/s per rad); the thesis gives none. kp is the measured best
         (above); the command line changes it (param kp=10). -->
    <param name="kp" value="12" min="0" max="30" />
    <param name="kd" value="0.1" min="0" max="2" />
    <param name="T" value="0.4" />
    <param name="A1" value="6.0" />
    <param name="A2" value="4.8" />
    <param name="A3" value="-9.6" />
    <param name="alpha1" value="30.0" />
    <param name="alpha2" value="-50.0" />
    <param name="alpha3" value="20.0" />

    <!-- frontal plane: hip roll and ankle roll, a quarter period ahead of the sagittal plane -->
    <fourier joint="&LThigh1;" kp="$kp" kd="$kd"><sine amplitude="-$A1" period="$T" phase="pi + pi/2" /></fourier>
    <fourier joint="&RThigh1;" kp="$kp" kd="$kd"><sine amplitude="-$A1" period="$T" phase="pi/2" /></fourier>
    <fourier joint="&LAnkle2;" kp="$kp" kd="$kd"><sine amplitude="$A1" period="$T" phase="pi + pi/2" /></fourier>
    <fourier joint="&RAnkle2;" kp="$kp" kd="$kd"><sine amplitude="$A1" period="$T" phase="pi/2" /></fourier>

    <!-- sagittal plane: hip pitch, knee, ankle pitch around a bent-knee posture -->
    <fourier joint="&LThigh2;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="pi" offset="$alpha1" /></fourier>
    <fourier joint="&RThigh2;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="0" offset="$alpha1" /></fourier>
    <fourier joint="&LKnee;" kp="$kp" kd="$kd"><sine amplitude="$A3" period="$T" phase="pi" offset="$alpha2" /></fourier>
    <fourier joint="&RKnee;" kp="$kp" kd="$kd"><sine amplitude="$A3" period="$T" phase="0" offset="$alpha2" /></fourier>
    <fourier joint="&LAnkle1;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="pi" offset="$alpha3" /></fourier>
    <fourier joint="&RAnkle1;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="0" offset="$alpha3" /></fourier>
</behavior>
