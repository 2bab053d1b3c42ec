<!--
  Side walk to the robot's left with the Omnidirectional Walking CPG (thesis §6.4, eq.
  6.8-6.33; §7.2.2): (a_r, Psi) = (-0.07, 0.15) as §7.2.2 gives them for the left, Table 7.8's
  stage values. The thesis measured 0.0345 m/s (Table 7.14, Figure 7.28). The walk to the right
  is this file mirrored (`mdlc mirror`: a_r and a_y negated, the right leg leading).

  Readings (docs/semantics.md, "The omnidirectional walk"): lambda = +1 for the left leg, so that
  a_r < 0 walks left as §7.2.2 says; eq. 6.22 with 1 - cos|a_p|; eq. 6.25's leg balance roll
  outwards (applied inwards, the sense of the shift, it rolls the right leg 8 degrees in and the
  NAO falls on its side: 10 of 10 runs of this file); the exact solution of the NAO's leg. PID gains by
  measuring: kp 6 (kp 4: 0.021 m/s, 6: 0.038, 8: 0.019-0.027 with more oscillation), kd 0.1.

  Measured on rcssservermj, nao0, velocity control:
    mdlc eval examples/nao/odw_side_left.xml with the options metric side, runs 10, jobs 1 (each
    option after its two hyphens, which an XML comment cannot hold):
    lateral velocity 0.037 +- 0.001 m/s to the left (10 runs), falls 0 of 10; torso oscillation 27.2 +- 0.4 deg/s
-->
<behavior name="OdwSideLeft" type="odw" robot="nao">
    <param name="kp" value="6" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <walk psi="0.15" ar="-0.07" kp="$kp" kd="$kd" />
</behavior>
