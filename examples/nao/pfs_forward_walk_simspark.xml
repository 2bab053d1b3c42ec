<!--
  The PFS forward walk for SimSpark (rcssserver3d 0.7.3), the server it is for;
  pfs_forward_walk_optimized.xml is the model's (docs/behaviors.md says which file is for which
  server). Parameters found by mdlc optimize for examples/nao/pfs_forward_walk.xml.
  The command: mdlc optimize examples/nao/pfs_forward_walk.xml, metric walk, algorithm cmaes,
  sigma 0.1, space examples/nao/pfs_forward_walk.space.toml (Table 7.9), server simspark, runs 2,
  jobs 2, seed 1, time 25m, from the file's values, Table 7.11's walk (0.571 m/s on SimSpark,
  curving right): 756 evaluations in 25 minutes on the 2-core machine; the best of the worse of
  2 runs 0.454 m/s after 1 evaluation, 0.513 after 39, 0.721 after 49, 0.7215 after 260 (the
  best; no better in the 496 after it).
  Then mdlc eval of this file, metric walk, server simspark, 10 runs: 0.691 +- 0.059 m/s forward,
  0 falls in 10, lateral 0.095 m/s on average (-0.06 to 0.43 by run), drift -2.4 to 3.5 deg/s
  (Table 7.19: 0.5055 m/s). On the model (rcssservermj), 10 runs: 0.706 +- 0.026 m/s, 0 falls.
  Its oscillators need up to 784 deg/s (the optimized walk's 1,140), still beyond the NAO's
  351.77 deg/s motors: the twelve warnings below. The comments below are the base file's,
  about Table 7.11's values.
  Objective: walk (forward velocity, m/s), maximised, worst of 2 runs per candidate (fall penalty 1).
  Algorithm: CMA-ES (cmaes: initial step 0.1 of every range), seed 1, budget none, 756 evaluations made.
  Measured on simspark: score -0.7215314663659774 at evaluation 260 (run seed 381583361): walk 0.7215 m/s worst, 0 falls.
  Searched: T in [0.2, 1], A1 in [45, 60], A2 in [0, 7], A3 in [40, 60], A4 in [30, 40], A5 in [45, 60], A6 in [0, 7], phi1 in [-3.141592653589793, 3.141592653589793], phi2 in [-3.141592653589793, 3.141592653589793], phi3 in [-3.141592653589793, 3.141592653589793], phi4 in [-3.141592653589793, 3.141592653589793], phi5 in [-3.141592653589793, 3.141592653589793], phi6 in [-3.141592653589793, 3.141592653589793], alpha1 in [-100, -80], alpha2 in [-7, 7], alpha3 in [20, 40], alpha4 in [-40, 30], alpha5 in [20, 40], alpha6 in [-7, 7].
-->
<!-- expect: warning mdl::check::may_exceed_limit, warning mdl::check::may_exceed_limit, warning mdl::check::may_exceed_limit, warning mdl::check::may_exceed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit, warning mdl::check::speed_limit -->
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
    <param name="T" value="0.47356549895124456" />
    <param name="A1" value="59.12326850883361" />
    <param name="A2" value="5.970508501673766" />
    <param name="A3" value="56.46313603769335" />
    <param name="A4" value="39.06062279237774" />
    <param name="A5" value="47.076024351691785" />
    <param name="A6" value="2.2752907395908553" />
    <param name="phi1" value="2.4410669189031484" />
    <param name="phi2" value="-2.9297426356933025" />
    <param name="phi3" value="-0.8849424793244838" />
    <param name="phi4" value="-2.5745590744854687" />
    <param name="phi5" value="0.9189769066758222" />
    <param name="phi6" value="-1.8850602308800535" />
    <param name="alpha1" value="-85.0487869481971" />
    <param name="alpha2" value="4.079150441114219" />
    <param name="alpha3" value="34.71591331557683" />
    <param name="alpha4" value="-31.323640880476795" />
    <param name="alpha5" value="23.594570835662942" />
    <param name="alpha6" value="-2.7753860528007213" />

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
