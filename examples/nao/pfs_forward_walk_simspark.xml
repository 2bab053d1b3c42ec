<!--
  The PFS forward walk for SimSpark (rcssserver3d 0.7.3), the server it is for;
  pfs_forward_walk_optimized.xml is the model's (docs/behaviors.md says which file is for which
  server). Parameters found by mdlc optimize (metric walk, algorithm cmaes, sigma 0.1, server
  simspark, runs 2, jobs 2), in two searches on SimSpark:
  1. Of examples/nao/pfs_forward_walk.xml, from Table 7.11's walk (0.571 m/s on SimSpark), in
     Table 7.9's space (space examples/nao/pfs_forward_walk.space.toml), seed 1, time 25m: the
     worse of 2 runs 0.7215 m/s after 260 of 756 evaluations, two parameters on their bounds
     (A1 59.1 of 60, A4 39.1 of 40).
  2. Of this file with those values, in a wider space with the gain kp searched too (space
     examples/nao/pfs_forward_walk_simspark.space.toml), seed 7, stopped and resumed (resume,
     time 60m): 2,784 evaluations in 93 min of wall time on the 2-core machine; the best
     worse-of-2 run 0.720 m/s after 1 evaluation, 0.776 after 287, 0.838 after 649, 0.897
     after 957, 0.932 after 1,115, 0.942 after 1,262, 0.949 after 2,443 (the best; none better
     in the 341 after it; its run seed 105261028; kp 7.58).
  Then mdlc eval of this file, metric walk, server simspark, 10 runs: 0.900 +- 0.044 m/s forward
  (0.819 to 0.950 by run), 0 falls in 10, lateral 0.163 m/s to the left on average (-0.007 to
  0.405 by run), drift -0.2 to 4.5 deg/s (Table 7.19: 0.5055 m/s; the goal of 1.0 m/s is not
  reached). On the model (rcssservermj), 10 runs: it falls on its face in all 10, at 1.7 s:
  what the search found on SimSpark does not carry to the model (docs/robots.md).
  Its oscillators need more than the NAO's 351.77 deg/s motors: the warnings below. The comments
  below are the base file's, about Table 7.11's values.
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
    <param name="kp" value="7.579978108821861" min="0" max="20" />
    <param name="kp0" value="3" min="0" max="20" />
    <param name="ramp" value="2" min="0.02" max="10" />
    <param name="kd" value="0.1" min="0" max="2" />
    <param name="T" value="0.4404595237035499" />
    <param name="A1" value="68.48287503241984" />
    <param name="A2" value="7.95745143449685" />
    <param name="A3" value="61.690002737694094" />
    <param name="A4" value="41.85386662790617" />
    <param name="A5" value="44.65944591113413" />
    <param name="A6" value="4.229677982756687" />
    <param name="phi1" value="2.515579028753539" />
    <param name="phi2" value="-2.3570840006516818" />
    <param name="phi3" value="0.25700947723358736" />
    <param name="phi4" value="-1.772658166043624" />
    <param name="phi5" value="2.168887433805539" />
    <param name="phi6" value="0.13043766280397717" />
    <param name="alpha1" value="-93.36269202775193" />
    <param name="alpha2" value="-1.2727497431179344" />
    <param name="alpha3" value="39.1020123433085" />
    <param name="alpha4" value="-33.75203966887142" />
    <param name="alpha5" value="28.36576340715407" />
    <param name="alpha6" value="0.9686502221385513" />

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
