<!--
  Parameters found by mdlc optimize for examples/nao/pfs_forward_walk.xml.
  The command: mdlc optimize examples/nao/pfs_forward_walk.xml, metric walk, algorithm cmaes,
  sigma 0.1, space examples/nao/pfs_forward_walk.space.toml (Table 7.9), runs 2, jobs 1, seed 1,
  time 2h, from the file's values (0.609 m/s), on a 2-core machine shared with a
  genetic-algorithm search of the same walk: 1283 evaluations in 2 hours, the best at
  evaluation 1138 (docs/optimize.md has the fitness curve).
  Then mdlc eval of this file, metric walk, 10 runs: 1.146 +- 0.019 m/s forward, 0 falls in 10,
  lateral -0.05 to -0.24 m/s, drift 0.0 to -1.7 deg/s (the file it came from: 0.609 m/s,
  drifting right 0.54 m/s). The comments below are that file's, about Table 7.11's values.
  Objective: walk (forward velocity, m/s), maximised, worst of 2 runs per candidate (fall penalty 1).
  Algorithm: CMA-ES (cmaes: initial step 0.1 of every range), seed 1, time 2 h, 1283 evaluations made.
  Measured: score -1.1599864208555588 at evaluation 1138 (run seed 705851420): walk 1.1600 m/s worst, 0 falls.
  Searched: T in [0.2, 1], A1 in [45, 60], A2 in [0, 7], A3 in [40, 60], A4 in [30, 40], A5 in [45, 60], A6 in [0, 7], phi1 in [-3.141592653589793, 3.141592653589793], phi2 in [-3.141592653589793, 3.141592653589793], phi3 in [-3.141592653589793, 3.141592653589793], phi4 in [-3.141592653589793, 3.141592653589793], phi5 in [-3.141592653589793, 3.141592653589793], phi6 in [-3.141592653589793, 3.141592653589793], alpha1 in [-100, -80], alpha2 in [-7, 7], alpha3 in [20, 40], alpha4 in [-40, 30], alpha5 in [20, 40], alpha6 in [-7, 7].
-->
<!-- mdlc: allow(may_exceed_limit, speed_limit) -->
<!-- Allowed: the walk's oscillators ask some joints for more than their range and speed; the runtime clamps the targets and the joints lag, and the walk is measured as it runs (below). -->
<!--
  Forward walk based on a partial Fourier series (thesis §7.3, eq. 7.2-7.13), with the parameters
  the genetic algorithm found (Table 7.11): twelve single-frequency oscillators sharing period T,
  the right leg and arm half a period (+pi) behind the left, the roll joints (Thigh1, Ankle2) in
  phase on both sides.

  Reading: as printed, in the server's raw sign convention, which is the one where this gait
  walks (ERRATA.md: both Thigh1 joints get the same value, so the body sways over the support
  foot; in the FCP convention it walks in a circle).

  Expected diagnostics (the published set exceeds the NAO's limits, which §7.9 denies):
  - the shoulders reach -145.65 deg (stop at -120) and the ankle pitch 75.14 deg (stop at 75):
    four may_exceed_limit warnings; the runtime clamps these targets;
  - with T = 0.371 s, the shoulders, hip pitch, knees and ankle pitch need 670-968 deg/s, beyond
    the 351.77 deg/s motors: eight speed_limit warnings (ERRATA.md measured about 17 rad/s).
  The first targets are far from the zero pose (knee about -78 deg, ankle about +74 deg at t = 0).

  Measured (mdlc eval examples/nao/pfs_forward_walk.xml, metric walk, 10 runs, on the NAO on
  rcssservermj, docs/eval.md), forward along the start heading: 0.609 ± 0.027 m/s, 0 falls in 10,
  at the default kp 5 (the thesis: 0.5055, Table 7.14); 0.515 ± 0.018 at kp 4, 0.474 ± 0.002 at
  kp 3; 6 of 10 fall at kp 6. It does not walk straight: it drifts right (-0.54 m/s lateral at
  kp 5, -0.30 at kp 4, turning 5-8 deg/s clockwise), so that over the ground it makes 0.81 m/s
  at kp 5. A constant hip yaw-pitch trim (both hips +-4 deg, or opposite) did not change the drift.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="PfsForwardWalk" type="fourier" robot="nao">
    <!-- The PID gains (eq. 5.8: rad/s per rad); the thesis gives none. kp is the measured best
         (above); the command line changes it (param kp=3). The stiffer kp is reached
         over the first $ramp seconds, from $kp0: the walk's first targets are 78 degrees from the
         standing pose, and at kp 4 or 5 that first swing knocked the NAO on its back at 1-2 s on
         rcssservermj; ramped, it walks (docs/eval.md, measured). -->
    <param name="kp" value="5" min="0" max="20" />
    <param name="kp0" value="3" min="0" max="20" />
    <param name="ramp" value="2" min="0.02" max="10" />
    <param name="kd" value="0.1" min="0" max="2" />
    <param name="T" value="0.2602109265794087" />
    <param name="A1" value="58.61710397296045" />
    <param name="A2" value="5.377441861977546" />
    <param name="A3" value="55.0518383346535" />
    <param name="A4" value="38.25637944317868" />
    <param name="A5" value="47.20663719566676" />
    <param name="A6" value="5.744603541247237" />
    <param name="phi1" value="2.812210950113677" />
    <param name="phi2" value="-2.4189896191673173" />
    <param name="phi3" value="0.5544033895402731" />
    <param name="phi4" value="-1.5414418979434994" />
    <param name="phi5" value="1.5506016126217945" />
    <param name="phi6" value="-0.95272824148085" />
    <param name="alpha1" value="-82.99917318942704" />
    <param name="alpha2" value="3.161635587387998" />
    <param name="alpha3" value="34.14950424406361" />
    <param name="alpha4" value="-38.9842657195483" />
    <param name="alpha5" value="30.648004416116038" />
    <param name="alpha6" value="-1.4756216684348384" />

    <!-- eq. 7.2, 7.3: shoulder pitch -->
    <fourier joint="&LShoulder1;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A1" period="$T" phase="$phi1" offset="$alpha1" /></fourier>
    <fourier joint="&RShoulder1;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A1" period="$T" phase="$phi1 + pi" offset="$alpha1" /></fourier>
    <!-- eq. 7.4, 7.5: hip roll, the same on both sides -->
    <fourier joint="&LThigh1;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A2" period="$T" phase="$phi2" offset="$alpha2" /></fourier>
    <fourier joint="&RThigh1;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A2" period="$T" phase="$phi2" offset="$alpha2" /></fourier>
    <!-- eq. 7.6, 7.7: hip pitch -->
    <fourier joint="&LThigh2;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A3" period="$T" phase="$phi3" offset="$alpha3" /></fourier>
    <fourier joint="&RThigh2;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A3" period="$T" phase="$phi3 + pi" offset="$alpha3" /></fourier>
    <!-- eq. 7.8, 7.9: knees -->
    <fourier joint="&LKnee;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A4" period="$T" phase="$phi4" offset="$alpha4" /></fourier>
    <fourier joint="&RKnee;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A4" period="$T" phase="$phi4 + pi" offset="$alpha4" /></fourier>
    <!-- eq. 7.10, 7.11: ankle pitch -->
    <fourier joint="&LAnkle1;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A5" period="$T" phase="$phi5" offset="$alpha5" /></fourier>
    <fourier joint="&RAnkle1;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A5" period="$T" phase="$phi5 + pi" offset="$alpha5" /></fourier>
    <!-- eq. 7.12, 7.13: ankle roll, the same on both sides -->
    <fourier joint="&LAnkle2;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A6" period="$T" phase="$phi6" offset="$alpha6" /></fourier>
    <fourier joint="&RAnkle2;" kp="$kp0 + ($kp - $kp0) * min(t / $ramp, 1)" kd="$kd"><sine amplitude="$A6" period="$T" phase="$phi6" offset="$alpha6" /></fourier>
</behavior>
