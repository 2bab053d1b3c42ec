<!--
  Forward walk with the Omnidirectional Walking CPG (thesis §6.4, eq. 6.8-6.33, after Behnke;
  §7.2.1): (a_p, Psi) = (0.25, 0.1) as §7.2.1 gives them, Table 7.8's stage values (the walk's
  defaults). The thesis measured 0.1008 m/s (Table 7.14, Figure 7.22).

  Readings (docs/semantics.md, "The omnidirectional walk"): lambda = +1 for the left leg (the
  printed -1 contradicts §7.2.2 and §7.2.3 with the shift of eq. 6.8); eq. 6.22's loading
  amplitude with 1 - cos|a_p| where the thesis prints 1 + cos (as printed the loading bends the
  support leg to eta_min while the other leg is lifted: this walk then falls in 6 of 10 runs,
  0.009 +- 0.010 m/s, and stepping in place in 10 of 10); eq. 6.25's leg balance roll outwards (it
  spreads the legs); the thesis's leg interface replaced by the exact solution of the NAO's leg
  (its 45-degree hip yaw-pitch, thigh and shank from robots/nao0/robot.xml). The thesis gives no
  PID gains: kp 8 (rad/s per rad) was chosen by measuring, 2 runs each (kp 3: 0.025 m/s, 4: 0.049,
  6: 0.082, 8: 0.101, 12: one of two runs falls), kd 0.1 as the other NAO gaits.

  Measured on rcssservermj, nao0, velocity control:
    mdlc eval examples/nao/odw_forward.xml with the options metric walk, runs 10, jobs 1 (each
    option after its two hyphens, which an XML comment cannot hold):
    forward velocity 0.102 +- 0.000 m/s (10 runs), falls 0 of 10; torso oscillation 16.2 +- 0.1 deg/s
-->
<behavior name="OdwForward" type="odw" robot="nao">
    <!-- The PID gains of the twelve leg joints (eq. 5.8); the command line changes them. -->
    <param name="kp" value="8" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <!-- psi in radians per 20 ms cycle, amplitudes in radians. -->
    <walk psi="0.1" ap="0.25" kp="$kp" kd="$kd" />
</behavior>
