<!--
  Turn around the spot to the left, counter-clockwise (thesis §7.5, eq. 7.25-7.36, parameters of
  Table 7.13) as a partial Fourier series: the side walk's oscillators with the roll amplitude
  equal to the pitch one (A2), plus the hip yaw-pitch joints (LHip/RHip). turn_right.xml is this
  file mirrored (`mdlc mirror`), not a copy.

  Reading: corrected, as in side_walk_left.xml (docs/thesis-errata.md): in the server's raw
  convention one leg is the other delayed by half a period, every joint, pitch and roll, without
  the printed leading minus. The hip yaw-pitch equations (7.35, 7.36) have no minus and no +pi to
  cancel and are kept as printed: both hips get the same value. The direction of the turn follows
  from which leg lags, which the thesis does not say: here the left leg lags, and the robot turns
  to its left. (On SimSpark this reading is the one that turns at all; on this model the printed
  roll signs turn too, at 48 deg/s at kp 10.)
  Measured (mdlc eval examples/nao/turn_left.xml, metric turn, 10 runs, on the NAO on
  rcssservermj, docs/eval.md): 57.2 ± 0.2 deg/s counter-clockwise, 0 falls in 10, at the default
  kp 16 (the thesis: 36.7, Table 7.16); 34.3 at kp 10; 71.3 ± 6.1 at kp 20, with 1 fall in 10.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="TurnLeft" type="fourier" robot="nao">
    <!-- The PID gains (eq. 5.8: rad/s per rad); the thesis gives none. kp is the measured best
         (above); the command line changes it (param kp=10). -->
    <param name="kp" value="16" min="0" max="30" />
    <param name="kd" value="0.1" min="0" max="2" />
    <param name="T" value="0.4" />
    <param name="A2" value="4.8" />
    <param name="A3" value="-9.6" />
    <param name="A4" value="-9.6" />
    <param name="alpha1" value="30.0" />
    <param name="alpha2" value="-50.0" />
    <param name="alpha3" value="20.0" />
    <param name="alpha4" value="-10.0" />

    <fourier joint="&LThigh1;" kp="$kp" kd="$kd"><sine amplitude="-$A2" period="$T" phase="pi + pi/2" /></fourier>
    <fourier joint="&RThigh1;" kp="$kp" kd="$kd"><sine amplitude="-$A2" period="$T" phase="pi/2" /></fourier>
    <fourier joint="&LAnkle2;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="pi + pi/2" /></fourier>
    <fourier joint="&RAnkle2;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="pi/2" /></fourier>

    <fourier joint="&LThigh2;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="pi" offset="$alpha1" /></fourier>
    <fourier joint="&RThigh2;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="0" offset="$alpha1" /></fourier>
    <fourier joint="&LKnee;" kp="$kp" kd="$kd"><sine amplitude="$A3" period="$T" phase="pi" offset="$alpha2" /></fourier>
    <fourier joint="&RKnee;" kp="$kp" kd="$kd"><sine amplitude="$A3" period="$T" phase="0" offset="$alpha2" /></fourier>
    <fourier joint="&LAnkle1;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="pi" offset="$alpha3" /></fourier>
    <fourier joint="&RAnkle1;" kp="$kp" kd="$kd"><sine amplitude="$A2" period="$T" phase="0" offset="$alpha3" /></fourier>

    <fourier joint="&LHip;" kp="$kp" kd="$kd"><sine amplitude="$A4" period="$T" phase="pi/2" offset="$alpha4" /></fourier>
    <fourier joint="&RHip;" kp="$kp" kd="$kd"><sine amplitude="$A4" period="$T" phase="pi/2" offset="$alpha4" /></fourier>
</behavior>
